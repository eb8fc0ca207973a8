"""Writes the 22 Imazu encounters as scenarios: ``scenarios/imazu/imazu01.yaml`` … ``imazu22.yaml``.

The cases are NTNU's COLAV simulator's (``usv_drake/data/colregs/imazu_cases.csv``): own
ship and targets at 10 m/s (targets 5 or 9 m/s in a few), 6-7 km apart. They are scaled to
the kinematic fleet by one factor, :data:`SCALE`, for distances and speeds alike, so every
time (to CPA, to the end) and every bearing and course is kept: the own ship's 10 m/s
becomes the fleet's cruise of 0.5 m/s, 7 km become 350 m. The own ship is a six-vessel
wedge (spacing 1.5 m) led by ``usv_1`` from its start toward its first waypoint; each target
is a moving obstacle (a hull of radius 0.5 m, a full-size ship of about 20 m) that holds
the direction of its first leg (waypoint 0 to 1) at its speed: the straight-line model of
the reference data, in which every CPA falls on the first legs (the file's initial course
differs from the leg by up to 23° in 32 targets; the leg is what its LOS guidance sails).
North is ``+y``, east ``+x``, the own ship's start the origin.

Usage: ``python tools/imazu_scenarios.py [--check]`` (``--check`` fails when a written file
differs from what it would write).
"""

import argparse
import csv
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "usv_drake" / "data" / "colregs" / "imazu_cases.csv"
OUT = ROOT / "scenarios" / "imazu"

#: Scenario metres per metre of the full-size encounter (and m/s per m/s).
SCALE = 0.05

#: Hull radius of a target ship in the scenario (m): 10 m of a full-size ship.
TARGET_RADIUS = 0.5


def _number(value: float) -> str:
    text = repr(round(value, 6))
    return text[:-2] if text.endswith(".0") else text


def _point(north: float, east: float, origin: tuple[float, float]) -> str:
    return f"[{_number((east - origin[1]) * SCALE)}, {_number((north - origin[0]) * SCALE)}]"


def scenario_text(case: int, rows: list[dict]) -> str:
    """The YAML of one case."""
    own = next(r for r in rows if r["role"] == "own")
    origin = (float(own["north_m"]), float(own["east_m"]))
    own_points = [tuple(map(float, p.split())) for p in own["waypoints"].split(";")]
    goal = _point(*own_points[-1], origin)
    targets = [r for r in rows if r["role"] == "target"]
    kind = own["scenario_type"]
    t_end = float(own["t_end_s"])
    lines = [
        f"# Imazu case {case} ({kind} in NTNU's COLAV simulator), written by",
        "# tools/imazu_scenarios.py from usv_drake/data/colregs/imazu_cases.csv:",
        f"# every distance and speed times {SCALE}, so times and bearings are the full-size ones.",
        f"name: imazu{case:02d}",
        "description: >",
        f"  Imazu case {case}: {len(targets)} target ship(s) against a six-vessel wedge sailing",
        f"  north at 0.5 m/s (10 m/s scaled by {SCALE}); the rule-following leader.",
        "controller: colregs",
        "generate:",
        "  formation: {shape: wedge, count: 6, spacing: 1.5, start: [0.0, 0.0]}",
        "  topology: {kind: star}",
        f"goal: {goal}",
        "goal_tolerance: 1.0",
        "obstacles:",
    ]
    for k, target in enumerate(targets, start=1):
        points = [tuple(map(float, p.split())) for p in target["waypoints"].split(";")]
        start = _point(*points[0], origin)
        # The first leg's direction (north/east to x/y): the ship holds it at its speed.
        north, east = points[1][0] - points[0][0], points[1][1] - points[0][1]
        heading = repr(math.atan2(north, east))
        speed = _number(float(target["speed_mps"]) * SCALE)
        lines.append(
            f"  - {{name: T{k}, position: {start}, radius: {_number(TARGET_RADIUS)}, "
            f"heading: {heading}, speed: {speed}}}"
        )
    lines += [
        "gains: {goal: 0.25, consensus: 0.5, leader_feedforward: 1.0, repulsion: 10.0,",
        "        saturation_length: 2.0}",
        "limits: {max_speed: 1.0, max_acceleration: 0.5}",
        "sensing: {detection_range: 1.0, leader_sees_vessels: false, followers_see_vessels: true}",
        "avoidance: {law: improved, gain: 1.0, exponent: 2.0, reference_length: 5.0}",
        "escape: {strategy: none}",
        f"colregs: {{length_scale: {SCALE}, cruise_speed: 0.5, horizon: 400.0, lookahead: 20.0}}",
        "hull_radius: 0.25",
        "time_step: 0.1",
        f"steps: {int(round(t_end / 0.1))}",
        "stop_at_goal: true",
        "",
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Writes (or with --check compares) every case; returns the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="fail when a file is stale")
    args = parser.parse_args(argv)
    with open(DATA, encoding="utf-8") as stream:
        rows = list(csv.DictReader(stream))
    cases = sorted({int(r["case"]) for r in rows})
    OUT.mkdir(parents=True, exist_ok=True)
    stale = []
    for case in cases:
        text = scenario_text(case, [r for r in rows if int(r["case"]) == case])
        path = OUT / f"imazu{case:02d}.yaml"
        if args.check:
            if not path.exists() or path.read_text(encoding="utf-8") != text:
                stale.append(path.name)
            continue
        path.write_text(text, encoding="utf-8")
    if stale:
        print(f"stale: {', '.join(stale)}; run python tools/imazu_scenarios.py", file=sys.stderr)
        return 1
    return 0 if math.isfinite(SCALE) else 1


if __name__ == "__main__":
    sys.exit(main())
