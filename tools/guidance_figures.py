"""Draws docs/images/guidance_<family>_<success|failure>.png from a benchmark's runs.csv.

For each family: the first successful and the first failing guided run of the CSV (of
``usv-drake bench avoidance --guidance ...``), run again and drawn with the planned path,
its corridor and the formation's slots. Usage::

    python tools/guidance_figures.py RUNS.csv [--base scenarios/paper.yaml] [--out docs/images]
        [--family F ...]
"""

import argparse
import csv
from pathlib import Path

from usv_drake.analysis.guidance_plots import figure_guided_run
from usv_drake.outputs.figures import save_figure
from usv_drake.scenario.loading import load_scenario
from usv_drake.studies.avoidance_bench import rerun


def main() -> None:
    """Reads the CSV, reruns one success and one failure per family, saves the figures."""
    parser = argparse.ArgumentParser()
    parser.add_argument("runs", type=Path)
    parser.add_argument("--base", type=Path, default=Path("scenarios/paper.yaml"))
    parser.add_argument("--out", type=Path, default=Path("docs/images"))
    parser.add_argument("--family", action="append", help="only these families (repeatable)")
    args = parser.parse_args()
    base = load_scenario(args.base)
    with args.runs.open() as handle:
        rows = [row for row in csv.DictReader(handle) if row["guidance"] != "none"]
    if args.family:
        rows = [row for row in rows if row["family"] in args.family]
    chosen: dict[tuple[str, bool], dict] = {}
    for row in rows:
        key = (row["family"], row["success"].lower() == "true")
        chosen.setdefault(key, row)
    for (family, success), row in sorted(chosen.items()):
        row = {**row, "field_seed": int(row["field_seed"])}
        path = args.out / f"guidance_{family}_{'success' if success else 'failure'}.png"
        save_figure(figure_guided_run(rerun(base, row)), path)
        print(f"wrote {path} ({family} {row['field_seed']}, {row['law']} + {row['guidance']})")


if __name__ == "__main__":
    main()
