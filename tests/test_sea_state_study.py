"""``usv-drake study sea-state``: its table and figures, and its refusals."""

import pytest

from usv_drake.cli import main
from usv_drake.cli.study import parse_heights


def test_the_study_writes_its_table_and_figures(tmp_path, capsys):
    out = tmp_path / "study"
    code = main(
        [
            "study",
            "sea-state",
            "scenarios/otter_waves.yaml",
            "--hs",
            "0,0.3",
            "--set",
            "steps=30",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    table = (out / "sea_state.txt").read_text().splitlines()
    assert "cross-track" in table[0] and len(table) == 4
    calm, rough = table[2].split(), table[3].split()
    assert calm[0] == "0.00" and rough[0] == "0.30"
    assert float(calm[4]) == 0.0  # the calm leader is on its own calm path
    assert float(rough[4]) > 0.0  # the sea pushes it off
    assert (out / "sea_state.png").stat().st_size > 0
    assert (out / "wave_response.png").stat().st_size > 0
    assert "otter_waves: the fleet in seas" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("0,x", "numbers separated by commas"),
        ("", "at least one"),
        ("0,-1", "from 0 to 20"),
        (",".join(["0.1"] * 21), "at most 20"),
    ],
)
def test_bad_heights_are_refused(text, words):
    with pytest.raises(Exception, match=words):
        parse_heights(text)


def test_a_sea_without_a_peak_is_refused_before_any_run(tmp_path, capsys):
    code = main(
        [
            "study",
            "sea-state",
            "scenarios/paper_otter.yaml",
            "--hs",
            "0,0.3",
            "--out",
            str(tmp_path / "s"),
        ]
    )
    assert code == 2
    assert "peak_frequency and peak_period" in capsys.readouterr().err
    assert not (tmp_path / "s").exists()


def test_bench_waves_needs_the_otter_and_a_bounded_count(capsys):
    assert main(["bench", "speed", "--waves", "100"]) == 2
    assert "needs --plant otter" in capsys.readouterr().err
    assert main(["bench", "speed", "--plant", "otter", "--waves", "5000"]) == 2
    assert "from 0 to 2048" in capsys.readouterr().err


def test_the_waves_row_reports_its_cost_over_the_calm_runs_timed_with_it():
    from usv_drake.studies.speed_bench import OTTER, OTTER_WAVES, TableRow, format_table

    calm = TableRow(OTTER, 100, 1000, (2.0, 2.2, 2.1), (1.9,) * 3, (0.1,) * 3, 200.0, 0.1)
    waves = TableRow(
        OTTER_WAVES,
        100,
        1000,
        (3.0, 3.3, 3.1),
        (2.9,) * 3,
        (0.1,) * 3,
        201.0,
        0.2,
        reference=(2.0, 2.0, 2.0),
    )
    lines = format_table([calm, waves])
    assert lines[-1].rstrip().endswith("1.55x calm")  # 3.1 / 2.0, not 3.1 / 2.1
