"""Writes the golden outputs of every shipped scenario into tests/data/golden/."""

import hashlib
import sys
import tempfile
from pathlib import Path

from usv_drake import load_scenario, simulate
from usv_drake.outputs.results import trajectory_csv, write_metrics, write_trajectory

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted((ROOT / "scenarios").glob("*.yaml"))
GOLDEN = ROOT / "tests" / "data" / "golden"
#: Scenarios whose trajectory is too large to commit: only its SHA-256 is kept.
HASHED = {"wedge_1000", "otter_fleet_100"}

#: Runs of ten seconds and more (the Otter's RK4 steps, a thousand vessels): in the slow
#: tier of the suite (``make test-slow``), the rest in ``make test``.
SLOW = {"paper_otter", "otter_waves", "otter_fleet_100", "wedge_1000"}
#: Steps of the short runs that other CPU dispatch settings must reproduce to the bit
#: (``tests/test_portable_bits.py``): enough for any rounding difference to show.
PREFIX_STEPS = 300


def prefix_digest(path: Path) -> str:
    """SHA-256 of the ``trajectory.csv`` of the scenario's first :data:`PREFIX_STEPS` steps."""
    result = simulate(load_scenario(path), steps=PREFIX_STEPS, progress=False)
    return hashlib.sha256(trajectory_csv(result).encode()).hexdigest()


def outputs(path: Path) -> tuple[bytes, bytes]:
    """The ``trajectory.csv`` and ``metrics.json`` bytes that ``usv-drake run`` writes."""
    result = simulate(load_scenario(path), progress=False)
    with tempfile.TemporaryDirectory() as folder:
        write_trajectory(result, Path(folder) / "trajectory.csv")
        write_metrics(result, Path(folder) / "metrics.json")
        return (Path(folder) / "trajectory.csv").read_bytes(), (
            Path(folder) / "metrics.json"
        ).read_bytes()


def main() -> None:
    """Regenerates the files of the scenarios named on the command line (default all)."""
    wanted = set(sys.argv[1:])
    for path in SCENARIOS:
        if wanted and path.stem not in wanted:
            continue
        trajectory, metrics = outputs(path)
        (GOLDEN / f"{path.stem}.metrics.json").write_bytes(metrics)
        if path.stem in HASHED:
            digest = hashlib.sha256(trajectory).hexdigest()
            (GOLDEN / f"{path.stem}.trajectory.sha256").write_text(digest + "\n")
        else:
            (GOLDEN / f"{path.stem}.trajectory.csv").write_bytes(trajectory)
        (GOLDEN / f"{path.stem}.prefix.sha256").write_text(prefix_digest(path) + "\n")
        print(path.stem)


if __name__ == "__main__":
    main()
