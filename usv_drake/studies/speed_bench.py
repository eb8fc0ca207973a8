"""Benchmarks that print figures (``usv-drake bench …``); no timed tests."""

import dataclasses
import math
import multiprocessing
import resource
import statistics
import time
from dataclasses import dataclass

from usv_drake.analysis.metrics import summarize
from usv_drake.scenario.loading import load_scenario, scenario_from_yaml
from usv_drake.scenario.schema import Scenario
from usv_drake.simulation import simulate, simulate_batch
from usv_drake.stopping import ignore_interrupts, quiet_start
from usv_drake.studies.numpy_loop import NUMPY, PORTABLE, run_numpy_loop
from usv_drake.wiring.fleet import build_fleet, resolved_fleet_mode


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

    Each pair runs the diagram (a fresh ``Simulator`` on a fleet built once, stop rule off),
    then :func:`usv_drake.studies.numpy_loop.run_numpy_loop` on the same scenario and steps
    as a user writes it (NumPy's functions: the baseline), then the same loop in the
    diagram's portable arithmetic, so all three meet the same load of the machine; each
    ratio is the median over the pairs of loop time / diagram time. One short untimed round
    warms all three up first.

    Args:
        scenario: A scenario the reference program describes (the loop refuses others),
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
    for arithmetic in (NUMPY, PORTABLE):
        run_numpy_loop(scenario, steps=min(steps, 20), stop_at_goal=False, arithmetic=arithmetic)
    simulate(scenario, steps=min(steps, 20), stop_at_goal=False, fleet=fleet)
    diagram, simulator, loop, portable = [], [], [], []
    for _ in range(pairs):
        start = time.perf_counter()
        result = simulate(scenario, steps=steps, stop_at_goal=False, fleet=fleet)
        diagram.append(time.perf_counter() - start)
        simulator.append(result.wall_time["simulating"])
        for times, arithmetic in ((loop, NUMPY), (portable, PORTABLE)):
            start = time.perf_counter()
            run_numpy_loop(scenario, steps=steps, stop_at_goal=False, arithmetic=arithmetic)
            times.append(time.perf_counter() - start)
    ratios = [b / a for a, b in zip(diagram, loop, strict=True)]
    portable_ratios = [b / a for a, b in zip(diagram, portable, strict=True)]
    median = statistics.median
    return "\n".join(
        [
            f"scenario {scenario.name}: {len(scenario.vessels)} vessels, {steps} steps, "
            f"{pairs} paired runs in one process (medians)",
            f"  per-vessel diagram     {median(diagram):8.3f} s  (Simulator alone "
            f"{median(simulator):.3f} s)",
            f"  plain NumPy loop       {median(loop):8.3f} s  (NumPy's functions, as a user "
            "writes it)",
            f"  loop / diagram         {median(ratios):8.2f}x  (min {min(ratios):.2f}, "
            f"max {max(ratios):.2f}; above 1 the diagram is faster)",
            f"  the loop, portable     {median(portable):8.3f} s  (the diagram's functions "
            f"and bits: {median(portable_ratios):.2f}x)",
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


def otter_scaling_scenario(size: int, fleet_mode: str, wave_components: int = 0) -> Scenario:
    """The Otter rows' fleet: ``size`` Otters in a wedge, in a current, through obstacles.

    As ``scenarios/otter_fleet_100.yaml`` (12 m between slots, 0.3 m/s cross current),
    1000 steps with no stop at the goal.

    Args:
        size: Number of vessels.
        fleet_mode: ``per_vessel`` or ``vectorized``.
        wave_components: With more than 0, the fleet sails in a 0.3 m JONSWAP sea (peak
            period 3 s) of this many components, one direction each.
    """
    half_width = max(20.0, 1.1 * (2.0 * size) ** 0.5 * 12.0)
    waves = ""
    if wave_components:
        waves = f"  waves: {{hs: 0.3, peak_period: 3.0, frequencies: {wave_components}, seed: 1}}\n"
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
{waves}gains: {{goal: 0.05, consensus: 0.1875, leader_feedforward: 1.0, repulsion: 10.0,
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


def _peak_mib() -> float:
    """This process's peak resident memory (MiB), Drake's and NumPy's native memory included."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux


def _time_built(scenario: Scenario, steps: int, repeats: int) -> dict:
    """Builds ``scenario`` once and times ``repeats`` runs of it (a worker's whole job)."""
    start = time.perf_counter()
    fleet = build_fleet(scenario)
    build = time.perf_counter() - start
    whole, simulating, metrics = timed_runs(scenario, fleet, steps, repeats)
    return {
        "build": build,
        "whole": whole,
        "simulating": simulating,
        "metrics": metrics,
        "peak_mib": _peak_mib(),
    }


def _time_one(size: int, fleet_mode: str, steps: int, repeats: int) -> dict:
    """Times one (size, mode) of the kinematic wedge; run in a fresh process."""
    return _time_built(scaling_scenario(size, fleet_mode), steps, repeats)


def _time_otter(size: int, fleet_mode: str, steps: int, repeats: int) -> dict:
    """Times one (size, mode) of the Otter wedge; run in a fresh process."""
    return _time_built(otter_scaling_scenario(size, fleet_mode), steps, repeats)


def _time_otter_waves(size: int, components: int, steps: int, repeats: int) -> dict:
    """Times the vectorised Otter wedge in a sea of ``components`` and in calm water, in turns.

    One run in waves, then one in calm water, ``repeats`` times, in one (fresh) process:
    both see the same machine load, so their ratio holds on a busy machine too.
    """
    waves = otter_scaling_scenario(size, "vectorized", components)
    calm = otter_scaling_scenario(size, "vectorized")
    start = time.perf_counter()
    waves_fleet = build_fleet(waves)
    build = time.perf_counter() - start
    calm_fleet = build_fleet(calm)
    whole, simulating, metrics, calm_whole = [], [], [], []
    for _ in range(repeats):
        timed = timed_runs(waves, waves_fleet, steps, 1)
        for times, more in zip((whole, simulating, metrics), timed, strict=True):
            times.extend(more)
        calm_whole.extend(timed_runs(calm, calm_fleet, steps, 1)[0])
    return {
        "build": build,
        "whole": whole,
        "simulating": simulating,
        "metrics": metrics,
        "peak_mib": _peak_mib(),
        "reference": calm_whole,
    }


def _time_batch(members: int, size: int, steps: int, repeats: int) -> dict:
    """Times a batch of ``members`` scaling fleets of ``size`` (fields seeded 1, 2, …)."""
    scenarios = [
        dataclasses.replace(scaling_scenario(size, "vectorized", 1 + b), steps=steps)
        for b in range(members)
    ]
    whole, simulating, metrics = [], [], []
    for _ in range(repeats):
        start = time.perf_counter()
        results = simulate_batch(scenarios)  # stop rule off: every member runs all steps
        metrics_start = time.perf_counter()
        for result in results:
            summarize(result)
        end = time.perf_counter()
        whole.append(end - start)
        metrics.append(end - metrics_start)
        simulating.append(sum(r.wall_time["simulating"] for r in results))
    return {
        "build": 0.0,
        "whole": whole,
        "simulating": simulating,
        "metrics": metrics,
        "peak_mib": _peak_mib(),
    }


# The scaling table: every entry timed in a fresh process, then one formatted table.

#: Fleet sizes of the table's kinematic rows.
TABLE_SIZES = (6, 50, 200, 1000, 5000)

#: Fleet sizes of the table's vectorised Otter rows (an Otter costs more per vessel-step).
TABLE_OTTER_SIZES = (6, 50, 200)

#: Most vessel-steps in one timed run: larger fleets run fewer steps (scaled per 1000).
MAX_VESSEL_STEPS = 1_000_000

#: The mode column of each kind of row, and the column that is the kind's reference.
KINEMATIC, KINEMATIC_PER_VESSEL = "vectorized", "per_vessel"
OTTER, OTTER_PER_VESSEL = "otter vectorized", "otter per-vessel"
#: The mode column of the vectorised Otter in waves; its last column is its cost over calm.
OTTER_WAVES = "otter waves"


@dataclass(frozen=True)
class TableRow:
    """One entry of the scaling table: a fleet in one mode and its timed runs.

    Attributes:
        mode: The mode column (``per_vessel``, ``vectorized``, ``otter vectorized``,
            ``otter per-vessel`` or ``batch BxS``).
        vessels: Vessels stepped together (a batch's members counted together).
        steps: Control steps per timed run.
        whole: Each run's whole ``simulate()`` call with its metrics (s).
        simulating: Each run's ``Simulator`` alone (s).
        metrics: Each run's end-of-run metrics alone (s).
        peak_mib: The worker process's peak resident memory (MiB).
        build: Building the diagram (s).
        skipped: Why the entry was not timed (then no figures), else empty.
        reference: For ``otter waves``: the same fleet's calm-water runs, timed in turn
            with these (s).
    """

    mode: str
    vessels: int
    steps: int = 0
    whole: tuple[float, ...] = ()
    simulating: tuple[float, ...] = ()
    metrics: tuple[float, ...] = ()
    peak_mib: float = 0.0
    build: float = 0.0
    skipped: str = ""
    reference: tuple[float, ...] = ()

    def per_1000_steps(self, times: tuple[float, ...]) -> float:
        """The median of ``times``, scaled to 1000 steps."""
        return statistics.median(times) * 1000.0 / self.steps

    @property
    def seconds(self) -> float:
        """The whole call's median per 1000 steps."""
        return self.per_1000_steps(self.whole)

    @property
    def micro_per_vessel_step(self) -> float:
        """The whole call's median per vessel and step (µs)."""
        return self.seconds / 1000.0 / self.vessels * 1e6


def growth_exponent(size: int, seconds: float, next_size: int, next_seconds: float) -> float:
    """How a time grows with the fleet: ``log(t₂ / t₁) / log(N₂ / N₁)``.

    1 is linear growth, 2 quadratic; ``N log N`` shows as a little above 1.

    Args:
        size: The smaller fleet ``N₁``.
        seconds: Its time ``t₁``.
        next_size: The larger fleet ``N₂``.
        next_seconds: Its time ``t₂``.

    Returns:
        The exponent.

    Raises:
        ValueError: When the sizes are equal or a size or time is not positive.
    """
    if min(size, next_size, seconds, next_seconds) <= 0 or size == next_size:
        raise ValueError("growth needs two different positive sizes and positive times")
    return math.log(next_seconds / seconds) / math.log(next_size / size)


def growth_exponents(rows: list[TableRow]) -> dict[int, tuple[float, float]]:
    """Each timed row's growth from the previous timed row of its mode, in table order.

    Args:
        rows: The table's rows.

    Returns:
        By row index: the exponents of the whole call and of the ``Simulator`` alone (a
        mode's first row, a batch and a skipped row have none).
    """
    previous: dict[str, TableRow] = {}
    exponents = {}
    for index, row in enumerate(rows):
        if row.skipped or row.mode.startswith("batch"):
            continue
        before = previous.get(row.mode)
        if before is not None and before.vessels != row.vessels:
            exponents[index] = (
                growth_exponent(before.vessels, before.seconds, row.vessels, row.seconds),
                growth_exponent(
                    before.vessels,
                    before.per_1000_steps(before.simulating),
                    row.vessels,
                    row.per_1000_steps(row.simulating),
                ),
            )
        previous[row.mode] = row
    return exponents


def _speed_up(row: TableRow, rows: list[TableRow]) -> str:
    """The last column: how many times faster than the row's reference.

    A vectorised row against the per-vessel row of the same fleet; a batch of ``B`` fleets
    of ``S`` vessels against ``B`` single runs of the faster ``S``-vessel kinematic row.
    """
    timed = [r for r in rows if not r.skipped]
    if row.mode == OTTER_WAVES:  # how many times the calm-water time the sea costs
        if row.reference:  # the calm runs timed in turn with these
            return f"{row.seconds / row.per_1000_steps(row.reference):.2f}x calm"
        for other in timed:
            if other.mode == OTTER and other.vessels == row.vessels:
                return f"{row.seconds / other.seconds:.2f}x calm"
    if row.mode in (KINEMATIC, OTTER):
        wanted = KINEMATIC_PER_VESSEL if row.mode == KINEMATIC else OTTER_PER_VESSEL
        for other in timed:
            if other.mode == wanted and other.vessels == row.vessels:
                return f"{other.seconds / row.seconds:.2f}x"
    if row.mode.startswith("batch "):
        members, size = (int(n) for n in row.mode.split()[1].split("x"))
        singles = [
            r.seconds
            for r in timed
            if r.mode in (KINEMATIC, KINEMATIC_PER_VESSEL) and r.vessels == size
        ]
        if singles:
            return f"{members * min(singles) / row.seconds:.2f}x"
    return ""


#: The table's header line.
TABLE_HEADER = (
    f"{'N':>5}  {'mode':<16} {'s/1000 steps':>12} {'sim only':>9} {'metrics':>8} "
    f"{'µs/vessel/step':>15} {'peak MiB':>9} {'build s':>8} {'steps':>6} "
    f"{'growth':>7} {'sim growth':>10}  {'speed-up':>9}"
)


def format_table(rows: list[TableRow]) -> list[str]:
    """The rows as the table's lines, header first (figures per 1000 steps, medians).

    Args:
        rows: The rows, in table order.

    Returns:
        Printable lines.
    """
    exponents = growth_exponents(rows)
    lines = [TABLE_HEADER]
    for index, row in enumerate(rows):
        if row.skipped:
            lines.append(f"{row.vessels:>5}  {row.mode:<16} skipped: {row.skipped}")
            continue
        growth, sim_growth = (f"{e:.2f}" for e in exponents.get(index, (math.nan,) * 2))
        growth, sim_growth = (g if g != "nan" else "—" for g in (growth, sim_growth))
        lines.append(
            f"{row.vessels:>5}  {row.mode:<16} {row.seconds:>12.3f} "
            f"{row.per_1000_steps(row.simulating):>9.3f} {row.per_1000_steps(row.metrics):>8.3f} "
            f"{row.micro_per_vessel_step:>15.1f} {row.peak_mib:>9.0f} {row.build:>8.2f} "
            f"{row.steps:>6} {growth:>7} {sim_growth:>10}  {_speed_up(row, rows):>9}"
        )
    return lines


def row_steps(vessels: int, steps: int, max_vessel_steps: int) -> int:
    """Steps per timed run of a fleet: ``steps``, or fewer so as not to pass the budget.

    Args:
        vessels: Vessels stepped together.
        steps: The steps asked for.
        max_vessel_steps: Most vessel-steps per run (0: no bound).
    """
    if max_vessel_steps <= 0:
        return steps
    return max(1, min(steps, max_vessel_steps // vessels))


def table_rows(
    sizes: list[int],
    otter_sizes: list[int],
    batch_members: int,
    steps: int = 1000,
    repeats: int = 5,
    per_vessel_max: int = 200,
    otter_per_vessel_max: int = 6,
    max_vessel_steps: int = MAX_VESSEL_STEPS,
    wave_components: int = 0,
) -> list[TableRow]:
    """Times every entry of the scaling table, each in a fresh worker process.

    A fresh process per entry makes its peak memory its own. The kinematic wedge runs in
    both fleet modes over ``sizes`` (per vessel up to ``per_vessel_max``), the Otter wedge
    vectorised over ``otter_sizes`` (per vessel up to ``otter_per_vessel_max``), then a
    batch of ``batch_members`` 6-vessel wedges.

    Args:
        sizes: Kinematic fleet sizes.
        otter_sizes: Otter fleet sizes (may be empty).
        batch_members: Members of the batch row (0: none).
        steps: Control steps per timed run (fewer for fleets beyond ``max_vessel_steps``).
        repeats: Timed runs per entry; the tables report medians.
        per_vessel_max: Largest kinematic fleet also timed per vessel.
        otter_per_vessel_max: Largest Otter fleet also timed per vessel.
        max_vessel_steps: Most vessel-steps per timed run (0: no bound).
        wave_components: With more than 0, each vectorised Otter row is followed by the same
            fleet in a sea of this many components (``otter waves``).

    Returns:
        The rows, in table order, skipped entries included.
    """
    jobs = []
    for size in sizes:
        for mode in (KINEMATIC_PER_VESSEL, KINEMATIC):
            jobs.append((mode, size, _time_one, (size, mode), per_vessel_max))
    for size in otter_sizes:
        for mode, fleet_mode in ((OTTER_PER_VESSEL, "per_vessel"), (OTTER, "vectorized")):
            jobs.append((mode, size, _time_otter, (size, fleet_mode), otter_per_vessel_max))
        if wave_components:
            arguments = (size, wave_components)
            jobs.append((OTTER_WAVES, size, _time_otter_waves, arguments, otter_per_vessel_max))
    if batch_members:
        jobs.append(
            (f"batch {batch_members}x6", 6 * batch_members, _time_batch, (batch_members, 6), 0)
        )
    context = multiprocessing.get_context("spawn")
    rows = []
    for mode, vessels, function, arguments, per_vessel_bound in jobs:
        if mode in (KINEMATIC_PER_VESSEL, OTTER_PER_VESSEL) and vessels > per_vessel_bound:
            rows.append(TableRow(mode, vessels, skipped=f"N > per-vessel max {per_vessel_bound}"))
            continue
        run_steps = row_steps(vessels, steps, max_vessel_steps)
        with quiet_start():
            pool = context.Pool(1, ignore_interrupts)
        try:
            data = pool.apply(function, (*arguments, run_steps, repeats))
            pool.close()
        finally:
            pool.terminate()  # at once, also when stopped
            pool.join()
        rows.append(
            TableRow(
                mode,
                vessels,
                run_steps,
                tuple(data["whole"]),
                tuple(data["simulating"]),
                tuple(data["metrics"]),
                data["peak_mib"],
                data["build"],
                reference=tuple(data.get("reference", ())),
            )
        )
    return rows


def speed_table(
    sizes: list[int],
    steps: int = 1000,
    repeats: int = 5,
    per_vessel_max: int = 200,
    otter_sizes: list[int] = (),
    batch_members: int = 0,
    max_vessel_steps: int = MAX_VESSEL_STEPS,
    otter_per_vessel_max: int = 6,
    wave_components: int = 0,
) -> str:
    """The ``bench speed`` scaling table, with a heading and notes that say how it was run.

    ``s/1000 steps`` is the whole ``simulate()`` call (simulation, logging and metrics, not
    building the diagram); ``sim only`` is the ``Simulator`` alone, ``metrics`` the
    end-of-run metrics alone; ``growth`` and ``sim growth`` are :func:`growth_exponent`
    of those from the mode's previous size. Arguments as :func:`table_rows`.

    Returns:
        Printable lines.
    """
    rows = table_rows(
        list(sizes),
        list(otter_sizes),
        batch_members,
        steps,
        repeats,
        per_vessel_max,
        otter_per_vessel_max,
        max_vessel_steps,
        wave_components,
    )
    lines = [
        f"bench speed: wedge fleets through an obstacle field, {repeats} runs per entry "
        "(medians), one fresh process per entry, figures per 1000 steps",
        *format_table(rows),
    ]
    fewer = sorted({(r.vessels, r.steps) for r in rows if not r.skipped and r.steps < steps})
    for vessels, run_steps in fewer:
        lines.append(
            f"note: N = {vessels} ran {run_steps} steps a run (at most {max_vessel_steps} "
            f"vessel-steps), scaled to 1000; fixed costs of a call are scaled with them"
        )
    return "\n".join(lines)


def extra_rows(
    plant: str,
    sizes: list[int],
    steps: int,
    repeats: int,
    per_vessel_max: int,
    batch_members: int,
) -> str:
    """Rows for the Otter (``plant == "otter"``) or the batch row alone, as the table's.

    The Otter rows come under the table's header; the batch row alone has none.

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
    otter = plant == "otter"
    rows = table_rows(
        [],
        sizes if otter else [],
        batch_members,
        steps,
        repeats,
        otter_per_vessel_max=per_vessel_max,
        max_vessel_steps=0,
    )
    lines = format_table([r for r in rows if not r.skipped])
    return "\n".join(lines if otter else lines[1:])
