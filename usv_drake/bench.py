"""Benchmarks that print figures (``usv-drake bench …``); no timed tests."""

import statistics
import time

from usv_drake.fleet import build_fleet
from usv_drake.scenario import Scenario
from usv_drake.simulation import simulate


def time_steps(scenario: Scenario, steps: int, repeats: int) -> list[float]:
    """Wall times of ``repeats`` runs of ``steps`` control steps (stop rule off).

    The diagram is built once; each run makes a fresh ``Simulator`` and context, so the
    figure is the simulation alone.

    Args:
        scenario: What to simulate.
        steps: Control steps per run.
        repeats: Number of runs.

    Returns:
        The wall time of each run (s).
    """
    fleet = build_fleet(scenario)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        simulate(scenario, steps=steps, stop_at_goal=False, fleet=fleet)
        times.append(time.perf_counter() - start)
    return times


def speed_report(scenario: Scenario, steps: int = 1000, repeats: int = 7) -> str:
    """The ``bench speed`` table for one scenario.

    Args:
        scenario: What to simulate.
        steps: Control steps per run.
        repeats: Number of runs; the median is reported.

    Returns:
        Printable lines.
    """
    build_start = time.perf_counter()
    build_fleet(scenario)
    build_time = time.perf_counter() - build_start
    times = time_steps(scenario, steps, repeats)
    median = statistics.median(times)
    size = len(scenario.vessels)
    lines = [
        f"scenario {scenario.name}: {size} vessels, {steps} steps, {repeats} runs "
        "(per-vessel mode)",
        f"  build diagram          {build_time * 1e3:8.1f} ms",
        f"  simulate, median       {median:8.3f} s  (min {min(times):.3f}, max {max(times):.3f})",
        f"  per vessel per step    {median / steps / size * 1e6:8.1f} µs",
    ]
    return "\n".join(lines)
