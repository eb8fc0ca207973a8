"""The Otter against Fossen's own 6-DOF model, on his reference manoeuvres.

tests/data/otter_fossen_manoeuvres.csv is the output of Fossen's ``vehicles/otter.py`` run
unchanged (see tests/data/README.md): both shaft speeds held from rest for 120 s. Each
manoeuvre is sailed again with the project's model, as its plant integrates it (RK4, two
substeps per 0.1 s), and compared: steady speed, yaw rate and turning radius over the last
60 s, and the path over the first 30 s.
"""

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from usv_drake.cli import main
from usv_drake.model.otter_dynamics import OtterParams, otter_model, otter_step
from usv_drake.studies import fidelity

DATA = Path(__file__).parent / "data" / "otter_fossen_manoeuvres.csv"
MODEL = otter_model()


def fossen(name):
    """One manoeuvre of the file, converted here from NED to the project's frames.

    NED: x north, y east (to starboard), yaw and r clockwise. The project: x forward at the
    start, y to port, ψ and r counter-clockwise. So x = north, y = -east, ψ = -yaw,
    v = -v_NED, r = -r_NED; the start (origin, heading 0) is the same in both.
    """
    with DATA.open() as file:
        rows = [row for row in csv.DictReader(file) if row["manoeuvre"] == name]
    command = (float(rows[0]["n_left_cmd"]), float(rows[0]["n_right_cmd"]))
    values = {k: np.array([float(row[k]) for row in rows]) for k in rows[0] if k != "manoeuvre"}
    return {
        "command": command,
        "t": values["t"],
        "xy": np.column_stack([values["north"], -values["east"]]),
        "psi": -values["yaw"],
        "uvr": np.column_stack([values["u"], -values["v"], -values["r"]]),
    }


def sail(command, seconds, model=MODEL):
    """The project's Otter from rest, every 0.1 s."""
    state, states = np.zeros(8), [np.zeros(8)]
    for _ in range(round(seconds / 0.1)):
        state = otter_step(state, np.array(command), np.zeros(2), np.zeros(2), model, 0.1, 2)
        states.append(state)
    return np.array(states)


def steady(xy, uvr):
    """(speed, yaw rate counter-clockwise, radius of the least-squares circle)."""
    design = np.column_stack([2 * xy, np.ones(len(xy))])
    (a, b, c), *_ = np.linalg.lstsq(design, np.sum(xy**2, axis=1), rcond=None)
    speed = float(np.mean(np.hypot(uvr[:, 0], uvr[:, 1])))
    return speed, float(np.mean(uvr[:, 2])), math.sqrt(c + a * a + b * b)


@pytest.fixture(scope="module")
def runs():
    names = ("straight_full", "turn_left_full_right_off", "turn_left_full_right_half")
    return {name: (fossen(name), sail(fossen(name)["command"], 120.0)) for name in names}


@pytest.mark.slow
def test_the_file_holds_fossens_published_figures(runs):
    # The reference README's steady figures, read back from the (decimated) file.
    for name, (speed, rate, radius) in {
        "turn_left_full_right_off": (1.545, 0.308, 5.02),
        "turn_left_full_right_half": (1.919, 0.296, 6.48),
    }.items():
        ref = runs[name][0]
        last = ref["t"] >= 60.0
        got = steady(ref["xy"][last], ref["uvr"][last])
        assert got == pytest.approx((speed, -rate, radius), abs=6e-3)  # clockwise: r < 0
    straight = runs["straight_full"][0]
    assert straight["uvr"][-1, 0] == pytest.approx(3.220, abs=5e-4)
    np.testing.assert_array_equal(straight["xy"][:, 1], 0.0)


@pytest.mark.slow
def test_straight_full_speed_within_3_percent(runs):
    ref, ours = runs["straight_full"]
    speed = ours[-600:, 3].mean()
    print(f"straight_full: {speed:.4f} m/s against Fossen's {ref['uvr'][-1, 0]:.4f}")
    assert speed == pytest.approx(ref["uvr"][-1, 0], rel=0.03)
    # In fact to 1e-6: the quasi-static trim is the 6-DOF model's straight-line equilibrium.
    assert speed == pytest.approx(ref["uvr"][-1, 0], rel=1e-6)
    assert np.all(ours[:, [1, 2, 4, 5]] == 0.0)  # straight: no sway, no yaw, no drift


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "radius_error", "rate_error"),
    [("turn_left_full_right_off", 0.003, 0.002), ("turn_left_full_right_half", 0.003, 0.002)],
)
def test_turning_radius_and_yaw_rate_within_5_percent(runs, name, radius_error, rate_error):
    ref, ours = runs[name]
    last = ref["t"] >= 60.0
    ref_speed, ref_rate, ref_radius = steady(ref["xy"][last], ref["uvr"][last])
    speed, rate, radius = steady(ours[600:, :2], ours[600:, 3:6])
    print(
        f"{name}: radius {radius:.3f} m against {ref_radius:.3f}, yaw rate {rate:.4f} against "
        f"{ref_rate:.4f} rad/s, speed {speed:.4f} against {ref_speed:.4f} m/s"
    )
    assert radius == pytest.approx(ref_radius, rel=0.05)
    assert rate == pytest.approx(ref_rate, rel=0.05)
    # What it measures today (0.12 % on both radii, 0.03 % and less on the rates; 1.1 and
    # 1.6 %, 0.6 and 1.0 % without the heel): a change of the model shows here first.
    assert radius == pytest.approx(ref_radius, rel=radius_error)
    assert rate == pytest.approx(ref_rate, rel=rate_error)
    assert rate < 0  # the left propeller pushes the bow to starboard: clockwise
    assert speed == pytest.approx(ref_speed, rel=0.003)


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "largest_gap"),
    [
        ("straight_full", 0.12),
        ("turn_left_full_right_off", 0.07),
        ("turn_left_full_right_half", 0.07),
    ],
)
def test_path_over_the_first_30_s(runs, name, largest_gap):
    ref, ours = runs[name]
    first = ref["t"] <= 30.0
    at = np.round(ref["t"][first] / 0.1).astype(int)  # the reference's times, on our grid
    gap = np.hypot(*(ours[at, :2] - ref["xy"][first]).T)
    heading_gap = np.abs(np.angle(np.exp(1j * (ours[at, 2] - ref["psi"][first]))))
    sailed = np.sum(np.hypot(*np.diff(ref["xy"][first], axis=0).T))
    print(f"{name}: paths {gap.max():.3f} m apart at most over {sailed:.1f} m sailed")
    # Measured 0.10, 0.05 and 0.05 m over 92, 45 and 55 m: the 6-DOF hull trims and heels
    # over its first second, this one at once.
    print(f"{name}: headings {heading_gap.max():.4f} rad apart at most")
    assert gap.max() < largest_gap
    assert heading_gap.max() < 0.01


def test_without_the_trim_it_is_the_bare_3dof_reduction():
    bare = otter_model(OtterParams(quasi_static_attitude=False))
    states = sail((bare.n_max, bare.n_max), 60.0, bare)
    # Full bollard pull against X_u alone: U_max = 6 kn, 4.1 % short of Fossen's 3.220.
    assert states[-1, 3] == pytest.approx(6 * 0.5144, rel=1e-9)


def test_the_study_converts_the_frames_as_the_test_does():
    manoeuvres = fidelity.load_manoeuvres(DATA)
    assert list(manoeuvres) == [
        "straight_full",
        "turn_left_full_right_off",
        "turn_left_full_right_half",
    ]
    for name, manoeuvre in manoeuvres.items():
        ref = fossen(name)
        assert manoeuvre.command == ref["command"]
        np.testing.assert_array_equal(manoeuvre.position, ref["xy"])
        np.testing.assert_array_equal(manoeuvre.heading, ref["psi"])
        np.testing.assert_array_equal(manoeuvre.velocity, ref["uvr"])
    # The copy shipped with the package for the command is this file.
    assert fidelity.REFERENCE_MANOEUVRES.read_bytes() == DATA.read_bytes()


@pytest.mark.slow
def test_fidelity_command_prints_the_side_by_side_table(capsys):
    assert main(["fidelity", "otter"]) == 0
    out = capsys.readouterr().out
    lines = {line.split(" | ")[0].strip("| "): line for line in out.splitlines()}
    off = lines["turn_left_full_right_off"]
    assert "| 1.545 | 1.546 | +0.1 % |" in off
    assert "| 0.308 | 0.308 | -0.0 % |" in off
    assert "| 5.02 | 5.02 | +0.1 % |" in off
    assert off.endswith("| 0.05 m of 45 m |")
    assert "| 3.220 | 3.220 |" in lines["straight_full"]
    assert "| 6.48 | 6.49 | +0.1 % |" in lines["turn_left_full_right_half"]
    assert main(["fidelity", "otter", "--bare"]) == 0
    bare = capsys.readouterr().out
    assert "| 3.220 | 3.086 | -4.1 % |" in bare and "| 5.02 | 4.86 | -3.1 % |" in bare


def test_fidelity_command_refuses_bad_reference_files(tmp_path, capsys):
    assert main(["fidelity", "otter", "--reference", str(tmp_path / "none.csv")]) == 2
    assert capsys.readouterr().err.strip().endswith("cannot be read (No such file or directory)")
    bad = tmp_path / "bad.csv"
    bad.write_text("manoeuvre,t\nx,0\n")
    assert main(["fidelity", "otter", "--reference", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {bad}") and "lacks the columns n_left_cmd" in err
    text = DATA.read_text().splitlines()
    text[5] = text[5].replace("straight_full,103.930864", "straight_full,nan", 1)
    bad.write_text("\n".join(text) + "\n")
    assert main(["fidelity", "otter", "--reference", str(bad)]) == 2
    assert "line 6: has a value that is not finite" in capsys.readouterr().err
    assert main(["fidelity", "otter", "--substeps", "0"]) == 2
    assert "--substeps: must be at least 1" in capsys.readouterr().err
