"""Benchmarks that print figures (``usv-drake bench …``); no timed tests."""

import dataclasses
import multiprocessing
import resource
import statistics
import time
from concurrent.futures import ProcessPoolExecutor

from usv_drake.analysis.metrics import summarize
from usv_drake.build.fleet import build_fleet, resolved_fleet_mode
from usv_drake.scenario.loading import load_scenario, scenario_from_yaml
from usv_drake.scenario.schema import Scenario
from usv_drake.simulation import simulate, simulate_batch
from usv_drake.studies.numpy_loop import run_numpy_loop


def time_steps(scenario: Scenario, steps: int, repeats: int) -> list[float]:
    """Wall times of ``repeats`` runs of ``steps`` control steps (stop rule off).

    The diagram is built once; each run makes a fresh ``Simulator`` and context, so the
    figure is the simulation and its metrics, not the building.

    Args:
        scenario: What to simulate.
        steps: Control steps per run.
        repeats: Number of runs.

    Returns:
        The wall time of each run (s).
    """
    return timed_runs(scenario, build_fleet(scenario), steps, repeats)[0]


def timed_runs(scenario: Scenario, fleet, steps: int, repeats: int) -> tuple[list, list, list]:
    """Runs a built fleet ``repeats`` times (stop rule off) and times each run.

    Args:
        scenario: What to simulate.
        fleet: The fleet built from it.
        steps: Control steps per run.
        repeats: Number of runs.

    Returns:
        ``(whole, simulating, metrics)``: the wall time of each ``simulate()`` call with
        its metrics (computed on first use, so asked for here), of its ``Simulator``
        alone, and of the metrics alone (s).
    """
    whole, simulating, metrics = [], [], []
    for _ in range(repeats):
        start = time.perf_counter()
        result = simulate(scenario, steps=steps, stop_at_goal=False, fleet=fleet)
        metrics_start = time.perf_counter()
        summarize(result)
        end = time.perf_counter()
        whole.append(end - start)
        simulating.append(result.wall_time["simulating"])
        metrics.append(end - metrics_start)
    return whole, simulating, metrics


def speed_report(scenario: Scenario, steps: int = 1000, repeats: int = 7) -> str:
    """The ``bench speed`` table for one scenario, in the fleet mode it resolves to.

    Args:
        scenario: What to simulate.
        steps: Control steps per run.
        repeats: Number of runs; the median is reported.

    Returns:
        Printable lines.
    """
    build_start = time.perf_counter()
    fleet = build_fleet(scenario)
    build_time = time.perf_counter() - build_start
    times, simulating, metrics = timed_runs(scenario, fleet, steps, repeats)
    median = statistics.median(times)
    size = len(scenario.vessels)
    mode = resolved_fleet_mode(scenario)
    asked = "" if scenario.fleet_mode == mode else f", fleet_mode {scenario.fleet_mode}"
    lines = [
        f"scenario {scenario.name}: {size} vessels, {steps} steps, {repeats} runs "
        f"({mode.replace('_', '-')} mode{asked})",
        f"  build diagram          {build_time * 1e3:8.1f} ms",
        f"  simulate, median       {median:8.3f} s  (min {min(times):.3f}, max {max(times):.3f})",
        f"  Simulator alone        {statistics.median(simulating):8.3f} s  (median; the rest "
        "is logging and metrics)",
        f"  metrics alone          {statistics.median(metrics):8.3f} s  (median)",
        f"  per vessel per step    {median / steps / size * 1e6:8.1f} µs",
    ]
    return "\n".join(lines)


# What avoidance between controllers and plants costs: the CBF filter and ORCA.

#: The variants of ``bench speed --avoidance``: a label and the overrides that make it.
AVOIDANCE_VARIANTS = (
    ("unfiltered", ("safety.filter=none",)),
    ("cbf filter", ("safety.filter=cbf",)),
    ("orca", ("safety.filter=none", "avoidance.law=orca")),
)


def avoidance_cost_report(
    scenario_path, steps: int = 1000, repeats: int = 3, modes=("per_vessel", "vectorized")
) -> str:
    """The cost per vessel-step of the CBF filter and of ORCA, against the unfiltered run.

    Each variant of :data:`AVOIDANCE_VARIANTS` is built once per fleet mode; the timed
    runs of the variants alternate in this one process (run 1 of each, then run 2, …), so
    that a slower or busier moment of the machine falls on all of them alike.

    Args:
        scenario_path: The scenario file (its fleet, obstacles and laws).
        steps: Control steps per run (stop rule off).
        repeats: Timed runs per variant; the median is reported.
        modes: The fleet modes timed.

    Returns:
        Printable lines.
    """
    lines = [
        f"bench speed --avoidance: {steps} steps x {repeats} runs (median), variants "
        "alternating in one process",
        f"{'mode':<11} {'variant':<11} {'s/run':>8} {'µs/vessel/step':>15} "
        f"{'added µs/vessel/step':>21} {'x unfiltered':>13}",
    ]
    for mode in modes:
        built = []
        for label, overrides in AVOIDANCE_VARIANTS:
            scenario = load_scenario(scenario_path, [*overrides, f"fleet_mode={mode}"])
            built.append((label, scenario, build_fleet(scenario)))
        times: dict[str, list[float]] = {label: [] for label, _, _ in built}
        for _ in range(repeats):
            for label, scenario, fleet in built:
                times[label] += timed_runs(scenario, fleet, steps, 1)[0]
        size = len(built[0][1].vessels)
        base = statistics.median(times[AVOIDANCE_VARIANTS[0][0]])
        for label, _, _ in built:
            median = statistics.median(times[label])
            per = median / steps / size * 1e6
            added = (median - base) / steps / size * 1e6
            lines.append(
                f"{mode:<11} {label:<11} {median:>8.3f} {per:>15.1f} {added:>21.1f} "
                f"{median / base:>12.2f}x"
            )
    return "\n".join(lines)


# The per-vessel diagram against the plain NumPy loop of the same law.


def versus_numpy_report(scenario: Scenario, steps: int = 1000, pairs: int = 7) -> str:
    """The per-vessel diagram and the plain NumPy loop, timed in pairs in this process.

    Each pair runs the diagram (a fresh ``Simulator`` on a fleet built once, stop rule off)
    and then :func:`usv_drake.studies.numpy_loop.run_numpy_loop` on the same scenario and
    steps, so both meet the same load of the machine; the ratio is the median over the
    pairs of loop time / diagram time. One short untimed pair warms both up first.

    Args:
        scenario: A scenario that ALGORITHM.md §2 describes (the loop refuses others),
            built in per-vessel mode whatever its ``fleet_mode``.
        steps: Control steps per run.
        pairs: Number of timed pairs; medians are reported.

    Returns:
        Printable lines.

    Raises:
        InputError: When the NumPy loop cannot run the scenario.
    """
    scenario = dataclasses.replace(scenario, fleet_mode="per_vessel")
    fleet = build_fleet(scenario)
    run_numpy_loop(scenario, steps=min(steps, 20), stop_at_goal=False)
    simulate(scenario, steps=min(steps, 20), stop_at_goal=False, fleet=fleet)
    diagram, simulator, loop = [], [], []
    for _ in range(pairs):
        start = time.perf_counter()
        result = simulate(scenario, steps=steps, stop_at_goal=False, fleet=fleet)
        diagram.append(time.perf_counter() - start)
        simulator.append(result.wall_time["simulating"])
        start = time.perf_counter()
        run_numpy_loop(scenario, steps=steps, stop_at_goal=False)
        loop.append(time.perf_counter() - start)
    ratios = [b / a for a, b in zip(diagram, loop, strict=True)]
    median = statistics.median
    return "\n".join(
        [
            f"scenario {scenario.name}: {len(scenario.vessels)} vessels, {steps} steps, "
            f"{pairs} paired runs in one process (medians)",
            f"  per-vessel diagram     {median(diagram):8.3f} s  (Simulator alone "
            f"{median(simulator):.3f} s)",
            f"  plain NumPy loop       {median(loop):8.3f} s",
            f"  loop / diagram         {median(ratios):8.2f}x  (min {min(ratios):.2f}, "
            f"max {max(ratios):.2f}; above 1 the diagram is faster)",
        ]
    )


# How the cost grows with the fleet, in both fleet modes.


def scaling_scenario(size: int, fleet_mode: str, obstacle_seed: int = 1) -> Scenario:
    """The fleet of the scaling table: a wedge of ``size`` vessels through an obstacle field.

    A wedge 2 m between slots (each follower listens to the three nearest vessels ahead),
    sailing toward a goal 200 m away through obstacles (0.01 per m², radius 0.2–0.6 m,
    seed 1) over the 50 m ahead of it and as wide as the formation.

    Args:
        size: Number of vessels.
        fleet_mode: ``per_vessel`` or ``vectorized``.
        obstacle_seed: Seed of the obstacle field (the batch row varies it per member).

    Returns:
        The scenario (1000 steps, no stop at the goal).
    """
    half_width = max(10.0, 1.1 * (2.0 * size) ** 0.5 * 2.0)
    text = f"""
name: scaling_{size}
goal: [200.0, 0.0]
generate:
  formation: {{shape: wedge, count: {size}, spacing: 2.0, start: [0.0, 0.0]}}
  topology: {{kind: knn, neighbours: 3}}
  obstacles: {{density: 0.01, region: [5.0, {-half_width}, 55.0, {half_width}],
              radius: [0.2, 0.6], seed: {obstacle_seed}}}
fleet_mode: {fleet_mode}
steps: 1000
stop_at_goal: false
"""
    return scenario_from_yaml(text, source=f"scaling_{size}")


def _time_one(size: int, fleet_mode: str, steps: int, repeats: int) -> dict:
    """Times one (size, mode) in this process; run in a fresh process for its peak memory."""
    scenario = scaling_scenario(size, fleet_mode)
    start = time.perf_counter()
    fleet = build_fleet(scenario)
    build = time.perf_counter() - start
    times, simulating, metrics = timed_runs(scenario, fleet, steps, repeats)
    peak_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    return {
        "build": build,
        "times": times,
        "simulating": simulating,
        "metrics": metrics,
        "peak_mib": peak_kib / 1024,
    }


def speed_table(
    sizes: list[int], steps: int = 1000, repeats: int = 3, per_vessel_max: int = 200
) -> str:
    """The ``bench speed`` scaling table: both fleet modes over fleet sizes.

    Every (size, mode) runs in a fresh worker process, so its peak memory (resident set,
    which includes Drake's and NumPy's native memory) is its own. ``s/1000 steps`` is the
    whole ``simulate()`` call (simulation, logging and metrics, not building the diagram);
    ``sim only`` is the ``Simulator`` alone, ``metrics`` the end-of-run metrics alone.

    Args:
        sizes: Fleet sizes.
        steps: Control steps per timed run (reported per 1000 steps).
        repeats: Timed runs per entry; the median is reported.
        per_vessel_max: Largest size also timed in per-vessel mode.

    Returns:
        Printable lines.
    """
    context = multiprocessing.get_context("spawn")
    rows = []
    for size in sizes:
        entry = {"size": size}
        for mode in ("per_vessel", "vectorized"):
            if mode == "per_vessel" and size > per_vessel_max:
                continue
            with ProcessPoolExecutor(max_workers=1, mp_context=context) as pool:
                entry[mode] = pool.submit(_time_one, size, mode, steps, repeats).result()
        rows.append(entry)
    scale = 1000.0 / steps
    lines = [
        f"bench speed: wedge fleets through an obstacle field, {steps} steps x {repeats} runs "
        "each (median), one fresh process per entry",
        f"{'N':>5}  {'mode':<10} {'s/1000 steps':>12} {'sim only':>9} {'metrics':>8} "
        f"{'µs/vessel/step':>15} "
        f"{'peak MiB':>9} {'build s':>8}  {'per-vessel/vectorised':>21}",
    ]
    for entry in rows:
        medians = {}
        for mode in ("per_vessel", "vectorized"):
            if mode not in entry:
                continue
            data = entry[mode]
            median = statistics.median(data["times"]) * scale
            medians[mode] = median
            per_vessel_step = median / 1000.0 / entry["size"] * 1e6
            ratio = ""
            if mode == "vectorized" and "per_vessel" in medians:
                ratio = f"{medians['per_vessel'] / median:.2f}x"
            simulating = statistics.median(data["simulating"]) * scale
            metrics = statistics.median(data["metrics"]) * scale
            lines.append(
                f"{entry['size']:>5}  {mode:<10} {median:>12.3f} {simulating:>9.3f} "
                f"{metrics:>8.3f} "
                f"{per_vessel_step:>15.1f} "
                f"{data['peak_mib']:>9.0f} {data['build']:>8.2f}  {ratio:>21}"
            )
    return "\n".join(lines)


# The batch row and the Otter rows of the table.


def _peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux


def _time_batch(members: int, size: int, steps: int, repeats: int) -> dict:
    """Times a batch of ``members`` scaling fleets of ``size`` (fields seeded 1, 2, …)."""
    scenarios = [
        dataclasses.replace(scaling_scenario(size, "vectorized", 1 + b), steps=steps)
        for b in range(members)
    ]
    times, simulating, metrics = [], [], []
    for _ in range(repeats):
        start = time.perf_counter()
        results = simulate_batch(scenarios)  # stop rule off: every member runs all steps
        metrics_start = time.perf_counter()
        for result in results:
            summarize(result)
        end = time.perf_counter()
        times.append(end - start)
        metrics.append(end - metrics_start)
        simulating.append(sum(r.wall_time["simulating"] for r in results))
    return {
        "build": 0.0,
        "times": times,
        "simulating": simulating,
        "metrics": metrics,
        "peak_mib": _peak_mib(),
    }


def otter_scaling_scenario(size: int, fleet_mode: str) -> Scenario:
    """The Otter rows' fleet: ``size`` Otters in a wedge, in a current, through obstacles.

    As ``scenarios/otter_fleet_100.yaml`` (12 m between slots, 0.3 m/s cross current),
    1000 steps with no stop at the goal.

    Args:
        size: Number of vessels.
        fleet_mode: ``per_vessel`` or ``vectorized``.
    """
    half_width = max(20.0, 1.1 * (2.0 * size) ** 0.5 * 12.0)
    text = f"""
name: otter_scaling_{size}
plant: otter
goal: [300.0, 0.0]
generate:
  formation: {{shape: wedge, count: {size}, spacing: 12.0, start: [0.0, 0.0]}}
  topology: {{kind: knn, neighbours: 3}}
  obstacles: {{count: 12, region: [30.0, {-half_width}, 70.0, {half_width}],
              radius: [1.0, 2.0], seed: 7, clearance: 6.0}}
environment:
  current: {{speed: 0.3, direction: 1.5707963267948966}}
gains: {{goal: 0.05, consensus: 0.1875, leader_feedforward: 1.0, repulsion: 10.0,
        saturation_length: 16.0}}
limits: {{max_speed: 1.5, max_acceleration: 10.0}}
sensing: {{detection_range: 8.0, leader_sees_vessels: false, followers_see_vessels: true}}
avoidance: {{law: traditional, gain: 1536.0}}
escape: {{strategy: random_kick, stall_speed: 0.3, min_goal_distance: 8.0}}
hull_radius: 1.14
fleet_mode: {fleet_mode}
steps: 1000
stop_at_goal: false
"""
    return scenario_from_yaml(text, source=f"otter_scaling_{size}")


def _time_otter(size: int, fleet_mode: str, steps: int, repeats: int) -> dict:
    scenario = otter_scaling_scenario(size, fleet_mode)
    start = time.perf_counter()
    fleet = build_fleet(scenario)
    build = time.perf_counter() - start
    times, simulating, metrics = timed_runs(scenario, fleet, steps, repeats)
    return {
        "build": build,
        "times": times,
        "simulating": simulating,
        "metrics": metrics,
        "peak_mib": _peak_mib(),
    }


def extra_rows(
    plant: str,
    sizes: list[int],
    steps: int,
    repeats: int,
    per_vessel_max: int,
    batch_members: int,
) -> str:
    """Rows for the Otter (``plant == "otter"``) or the batch row, formatted as the table's.

    Each entry runs in a fresh worker process, as the table's do. ``µs/vessel/step`` of
    the batch row counts every member's vessels.

    Args:
        plant: ``otter`` for the Otter rows over ``sizes``; otherwise the batch row only.
        sizes: Otter fleet sizes.
        steps: Control steps per timed run.
        repeats: Timed runs per entry; the median is reported.
        per_vessel_max: Largest Otter fleet also timed per vessel.
        batch_members: Members of the batch row of 6-vessel fleets (0: no batch row).

    Returns:
        Printable lines.
    """
    context = multiprocessing.get_context("spawn")
    scale = 1000.0 / steps
    lines = []
    if plant == "otter":
        lines.append(
            f"{'N':>5}  {'mode':<16} {'s/1000 steps':>12} {'sim only':>9} {'metrics':>8} "
            f"{'µs/vessel/step':>15} {'peak MiB':>9} {'build s':>8}  "
            f"{'per-vessel/vectorised':>21}"
        )
    jobs = []
    if plant == "otter":
        for size in sizes:
            for mode in ("per_vessel", "vectorized"):
                if mode == "per_vessel" and size > per_vessel_max:
                    continue
                jobs.append((f"otter {mode.replace('_', '-')}", size, _time_otter, (size, mode)))
    if batch_members:
        jobs.append(
            (f"batch {batch_members}x6", 6 * batch_members, _time_batch, (batch_members, 6))
        )
    medians: dict[int, float] = {}
    for label, vessels, function, arguments in jobs:
        with ProcessPoolExecutor(max_workers=1, mp_context=context) as pool:
            data = pool.submit(function, *arguments, steps, repeats).result()
        median = statistics.median(data["times"]) * scale
        ratio = ""
        if label == "otter vectorized" and vessels in medians:
            ratio = f"{medians[vessels] / median:.2f}x"
        if label == "otter per-vessel":
            medians[vessels] = median
        simulating = statistics.median(data["simulating"]) * scale
        metrics = statistics.median(data["metrics"]) * scale
        lines.append(
            f"{vessels:>5}  {label:<16} {median:>12.3f} {simulating:>9.3f} {metrics:>8.3f} "
            f"{median / 1000.0 / vessels * 1e6:>15.1f} {data['peak_mib']:>9.0f} "
            f"{data['build']:>8.2f}  {ratio:>21}"
        )
    return "\n".join(lines)
