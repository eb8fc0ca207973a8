"""The Otter's wave RAO table and mesh, the loads summed from it, and seas in the plants.

Reference numbers: MSS-Capytaine's ``vessels_capytaine/otter_55kg_csv/results/
hydrostatics.json`` (cybergalactic/MSS-Capytaine, commit 4909a30, MIT licence), for the hull
whose offsets tools/data/otter_55kg_offset_points.csv copies: displaced mass 55.00000000492275
kg, waterplane area 0.681372442846427 m², GM_T 1.77839982231667 m, centre of flotation
x = 0.06105837790153742 m (forward of midships); centre of gravity from its config.json.
"""

import copy
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from usv_drake import load_scenario, simulate
from usv_drake.model.rao_table import TABLE_DOFS, otter_rao_table
from usv_drake.model.sea_state import WaveParams
from usv_drake.model.wave_components import WaveComponents, stokes_drift, wave_components
from usv_drake.model.wave_loads import wave_load_model, wave_loads
from usv_drake.simulation import simulate_batch

RHO, G = 1025.0, 9.81
DISPLACED_MASS = 55.00000000492275
WATERPLANE_AREA = 0.681372442846427
GM_T = 1.77839982231667
FLOTATION_X = 0.06105837790153742
CENTRE_OF_GRAVITY_HEIGHT = 0.199  # above the waterline (config.json: z = -0.199 down)

ROOT = Path(__file__).resolve().parent.parent
TABLE = otter_rao_table()
SURGE, SWAY, HEAVE, PITCH, YAW = (
    TABLE_DOFS.index(d) for d in ("surge", "sway", "heave", "pitch", "yaw")
)


def _tool():
    spec = importlib.util.spec_from_file_location(
        "otter_wave_raos", ROOT / "tools" / "otter_wave_raos.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _triangles(faces):
    return np.concatenate([faces[:, [0, 1, 2]], faces[:, [0, 2, 3]]])


def _mesh_hydrostatics(faces):
    """Volume, waterplane area and GM_T of a closed-by-the-waterplane mesh (divergence theorem)."""
    tri = _triangles(faces)
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    area_normal = 0.5 * np.cross(b - a, c - a)  # outward normal × area
    nz = area_normal[:, 2]
    mids = [(a + b) / 2, (b + c) / 2, (c + a) / 2]  # edge midpoints: exact for quadratics
    mean_z = (a[:, 2] + b[:, 2] + c[:, 2]) / 3.0
    volume = np.sum(mean_z * nz)
    waterplane = -np.sum(nz)
    inertia_t = -np.sum(sum(m[:, 1] ** 2 for m in mids) / 3.0 * nz)
    buoyancy_z = np.sum(sum(m[:, 2] ** 2 for m in mids) / 3.0 * nz) / 2.0 / volume
    gm_t = buoyancy_z + inertia_t / volume - CENTRE_OF_GRAVITY_HEIGHT
    return RHO * volume, waterplane, gm_t


def test_the_mesh_hydrostatics_match_mss_capytaine_within_2_percent():
    mass, waterplane, gm_t = _mesh_hydrostatics(_tool().hull_faces(8, 24))
    assert mass == pytest.approx(DISPLACED_MASS, rel=0.02)
    assert waterplane == pytest.approx(WATERPLANE_AREA, rel=0.02)
    assert gm_t == pytest.approx(GM_T, rel=0.02)


def test_the_table_says_which_mesh_it_came_from():
    assert "capytaine 3.0.0" in TABLE.source
    assert "8 points per section, 24 stations" in TABLE.source
    assert TABLE.frequency[0] == 0.2 and TABLE.frequency[-1] == 9.0
    assert TABLE.direction[0] == 0.0 and TABLE.direction[-1] == pytest.approx(2 * math.pi)
    assert np.allclose(np.diff(TABLE.direction), math.pi / 12)


def _direction(degrees):
    return int(np.argmin(np.abs(TABLE.direction - math.radians(degrees))))


def test_head_and_following_seas_give_no_sway_force_and_no_yaw_moment():
    # Zero by the hull's port–starboard symmetry; the mesh and its lid keep it to a few
    # parts in 10⁴ of the largest sway force and yaw moment.
    largest_sway = np.abs(TABLE.force[:, :, SWAY]).max()
    largest_yaw = np.abs(TABLE.force[:, :, YAW]).max()
    for degrees in (0, 180, 360):
        j = _direction(degrees)
        assert np.abs(TABLE.force[:, j, SWAY]).max() <= 1e-3 * largest_sway
        assert np.abs(TABLE.force[:, j, YAW]).max() <= 1e-3 * largest_yaw
        assert np.abs(TABLE.drift[:, j, 1]).max() <= 1e-3 * np.abs(TABLE.drift[:, :, 1]).max()


def test_beam_seas_give_almost_no_surge_force():
    # The Froude–Krylov surge force of a wave travelling along y vanishes (its pressure does
    # not vary along x); what is left is diffraction by the hull's unequal bow and stern,
    # a few per cent of the beam sea's sway force over the Otter's seas (0.4–4 rad/s).
    band = (TABLE.frequency >= 0.4) & (TABLE.frequency <= 4.0)
    for degrees in (90, 270):
        j = _direction(degrees)
        surge = np.abs(TABLE.force[band, j, SURGE])
        sway = np.abs(TABLE.force[band, j, SWAY])
        assert np.all(surge <= 0.05 * sway)


def test_low_frequency_heave_and_pitch_approach_the_hydrostatic_limit():
    # A long wave lifts the hull as a change of level would: F3 → ρ g A_wp a and
    # M5 → −ρ g A_wp x_F a (bow-down positive, about the body origin), in phase with it.
    heave_limit = RHO * G * WATERPLANE_AREA
    pitch_limit = -RHO * G * WATERPLANE_AREA * FLOTATION_X
    for degrees in (0, 90, 180):
        j = _direction(degrees)
        heave = TABLE.force[:4, j, HEAVE]
        pitch = TABLE.force[:4, j, PITCH]
        heave_error = np.abs(heave / heave_limit - 1.0)
        pitch_error = np.abs(pitch / pitch_limit - 1.0)
        assert heave_error[0] <= 0.01 and pitch_error[0] <= 0.02
        assert np.all(np.diff(heave_error) > 0.0)  # closer as ω falls


def test_following_seas_push_in_phase_with_the_slope():
    # Long waves: surge force ≈ −(1 + C_a) ρ g V k a sin θ for elevation a cos θ, so in MSS's
    # form Im H ≈ (1 + C_a) ρ g V k with a small added-mass coefficient C_a ≥ 0.
    k = TABLE.frequency[:6] ** 2 / G
    ratio = TABLE.force[:6, 0, SURGE].imag / (G * DISPLACED_MASS * k)
    assert np.all((ratio > 1.0) & (ratio < 1.2))


def test_mean_drift_pushes_along_the_waves():
    # Where the hull reflects waves (short ones), the drift goes the way the waves travel.
    short = TABLE.frequency >= 4.0
    assert np.all(TABLE.drift[short, _direction(180), 0] < 0.0)
    assert np.all(TABLE.drift[short, _direction(0), 0] > 0.0)
    assert np.all(TABLE.drift[short, _direction(90), 1] > 0.0)


def _one_component(omega, direction, amplitude=0.2, phase=0.4):
    k = omega * omega / G
    return WaveComponents(
        frequency=np.array([omega]),
        direction=np.array([direction]),
        amplitude=np.array([amplitude]),
        phase=np.array([phase]),
        wavenumber_x=np.array([k * math.cos(direction)]),
        wavenumber_y=np.array([k * math.sin(direction)]),
    )


def test_a_component_on_a_table_node_gives_the_rao_amplitude_and_phase():
    i, j = 9, _direction(120)  # ω = 2.0 rad/s, waves 120° from the bow
    heading = 0.3
    components = _one_component(TABLE.frequency[i], TABLE.direction[j] + heading)
    model = wave_load_model(components, TABLE)
    first, drift = wave_loads(model, np.array([0.0]), np.array([0.0]), np.array([heading]), 2.5)
    theta = TABLE.frequency[i] * 2.5 + 0.4
    for column, dof in enumerate((SURGE, SWAY, YAW)):
        h = TABLE.force[i, j, dof]
        expected = 0.2 * abs(h) * math.cos(theta + np.angle(h))
        assert first[0, column] == pytest.approx(expected, rel=1e-9, abs=1e-9)
    assert drift[0] == pytest.approx(0.04 * TABLE.drift[i, j], rel=1e-12)


def test_between_directions_the_rao_is_interpolated_on_its_parts():
    i, j = 12, _direction(60)
    components = _one_component(
        TABLE.frequency[i], 0.5 * (TABLE.direction[j] + TABLE.direction[j + 1])
    )
    model = wave_load_model(components, TABLE)
    first, _ = wave_loads(model, np.array([0.0]), np.array([0.0]), np.array([0.0]), 0.0)
    h = 0.5 * (TABLE.force[i, j, SWAY] + TABLE.force[i, j + 1, SWAY])
    assert first[0, 1] == pytest.approx(0.2 * (h.real * math.cos(0.4) - h.imag * math.sin(0.4)))


def _waves_scenario(path, steps, **waves):
    scenario = load_scenario(path)
    scenario.environment.waves = WaveParams(**waves)
    scenario.steps = steps
    return scenario


SEA = {"hs": 0.3, "peak_period": 3.0, "direction": 2.4, "frequencies": 40, "seed": 7}


@pytest.mark.slow
def test_the_otter_fleet_in_waves_gives_the_same_bytes_per_vessel_and_vectorised():
    spread = {**SEA, "spreading": "cos2s", "directions": 3}  # several relative directions
    scenario = _waves_scenario("scenarios/paper_otter.yaml", 40, **spread)
    runs = {}
    for mode in ("per_vessel", "vectorized"):
        scenario.fleet_mode = mode
        runs[mode] = simulate(scenario).states
    assert runs["per_vessel"].tobytes() == runs["vectorized"].tobytes()
    calm = copy.deepcopy(scenario)
    calm.environment.waves = WaveParams()
    assert not np.array_equal(simulate(calm).states, runs["vectorized"])


def test_the_kinematic_fleet_drifts_the_same_bytes_per_vessel_vectorised_and_batched():
    scenario = _waves_scenario("scenarios/paper.yaml", 60, **SEA)
    runs = {}
    for mode in ("per_vessel", "vectorized"):
        scenario.fleet_mode = mode
        runs[mode] = simulate(scenario).states
    other = copy.deepcopy(scenario)
    other.seed = scenario.seed + 1
    batched = simulate_batch([scenario, other])[0].states
    assert runs["per_vessel"].tobytes() == runs["vectorized"].tobytes() == batched.tobytes()


def test_a_kinematic_vessel_without_a_command_drifts_with_the_stokes_drift():
    from pydrake.systems.analysis import Simulator

    from usv_drake.systems.plant import UsvPlant
    from usv_drake.systems.vectorized_fleet import fleet_plant_step

    drift = stokes_drift(wave_components(WaveParams(**SEA)))
    assert np.hypot(*drift) > 0.0
    state = np.array([[1.0, 2.0, 0.0, 0.0, 0.0]])
    stepped = fleet_plant_step(state, np.zeros((1, 2)), 1.5, 1.0, 0.1, drift)
    assert stepped[0, :2].tolist() == [1.0 + 0.1 * (0.0 + drift[0]), 2.0 + 0.1 * (0.0 + drift[1])]
    plant = UsvPlant(np.array([1.0, 2.0, 0.0]), 1.5, 1.0, 0.1, drift)
    context = plant.CreateDefaultContext()
    plant.command_port.FixValue(context, np.zeros(2))
    simulator = Simulator(plant, context)
    simulator.AdvanceTo(0.05)  # one update, at t = 0
    assert context.get_discrete_state_vector().value()[:2].tolist() == stepped[0, :2].tolist()
