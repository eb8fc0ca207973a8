"""Parameter sweeps: many runs of one base scenario, across worker processes or a cluster.

A sweep file names a base scenario and what to vary::

    base: paper_reference.yaml        # relative to the sweep file
    set: [steps=400]                  # optional overrides applied to every run
    grid:                             # every combination, in the order written
      gains.consensus: [0.3, 0.5, 0.8]
      seed: [1, 2]
    random:                           # and/or samples drawn with a seed
      samples: 4
      seed: 42
      parameters:
        gains.repulsion: {uniform: [5.0, 15.0]}
        sensing.detection_range: {choice: [0.8, 1.0, 1.2]}
        communication.delay_steps: {integers: [1, 4]}   # 1, 2 or 3

Runs are the grid's points times the random samples (run ids from 0). Each run is sent to
a worker as the base scenario's text plus its overrides (diagrams do not pickle; text
does), simulated, and answered with one row of metrics. Rows are appended to the CSV as
runs finish, so a killed sweep keeps what it finished; started again it skips those runs.
A failed run is a row with ``status = failed`` and its error. When every run has a row
the CSV is rewritten in run order, so the same sweep gives the same file whichever
executor ran it.

Runs that can share a batch (the same :func:`usv_drake.wiring.batched.batch_key`: they
differ only in seeds, obstacles, goals, starts, formations, steps or stop rule) are sent
together and simulated side by side in one diagram
(:func:`usv_drake.simulation.simulate_batch`); each row is the one its run alone gives,
value for value. A batch that fails in any way is run again one run at a time, so a
failing run fails alone with its own error and the others keep their rows.
"""

import csv
import io
import itertools
import logging
import math
import multiprocessing
import os
import time
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from multiprocessing.connection import wait
from pathlib import Path

import numpy as np
import yaml

from usv_drake.analysis.columns import available_columns, column_named, columns
from usv_drake.analysis.metrics import RunMetrics
from usv_drake.errors import InputError, Problem
from usv_drake.outputs.files import write_atomically
from usv_drake.plugins import PluginError, load_plugins, loaded_plugins
from usv_drake.progress import ProgressBar
from usv_drake.scenario.loading import (
    canonical_key,
    parse_yaml,
    read_text,
    scenario_from_yaml,
    schema_problems,
)
from usv_drake.simulation import simulate, simulate_batch
from usv_drake.stopping import ignore_interrupts, quiet_start
from usv_drake.studies.batching import batch_size, in_batches
from usv_drake.wiring.batched import batch_key

#: The columns every sweep CSV starts with; the varied parameters follow, then METRIC_COLUMNS.
LEAD_COLUMNS = ("run", "status", "error")

#: The metric columns of a sweep CSV unless its file's ``columns`` (or ``--columns``) says
#: otherwise: one number (or flag) per run, summarising its metrics (names of
#: :func:`usv_drake.analysis.columns.available_columns`).
METRIC_COLUMNS = (
    "vessels",
    "steps",
    "arrived",
    "arrival_step",
    "arrival_time",
    "fleet_arrived",
    "fleet_arrival_time",
    "final_leader_x",
    "final_leader_y",
    "worst_final_formation_error",
    "worst_max_formation_error",
    "mean_rms_formation_error",
    "min_separation",
    "min_clearance",
    "collisions",
    "escapes",
    "path_ratio",
)

DISTRIBUTIONS = ("uniform", "integers", "choice")

#: Most runs a sweep lists (and ``bench avoidance`` starts): a bound on the work a file or
#: an option can ask for; a day of runs of a fraction of a second each.
MAX_RUNS = 100_000

_RAISE_RUNS = "a bound on work; raise MAX_RUNS in usv_drake/studies/sweep.py if you mean it"


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep, as sent to a worker (plain data: it pickles).

    Attributes:
        run: Run id (0-based).
        values: The varied parameters, ``key.path -> YAML text of the value``.
        scenario_text: The base scenario's YAML.
        source: Where the base scenario came from, for messages.
        overrides: Every ``key.path=value`` applied, the sweep's ``set`` first.
        columns: The metric columns of its row (names of
            :func:`usv_drake.analysis.columns.available_columns`).
    """

    run: int
    values: dict[str, str]
    scenario_text: str
    source: str
    overrides: tuple[str, ...]
    columns: tuple[str, ...] = METRIC_COLUMNS


@dataclass(frozen=True)
class Sweep:
    """A loaded sweep file.

    Attributes:
        path: The sweep file.
        base: The base scenario file.
        parameters: The varied keys, in column order.
        runs: Every run.
        metric_columns: The metric columns, after the parameters (the file's ``columns``,
            or :data:`METRIC_COLUMNS`).
    """

    path: Path
    base: Path
    parameters: tuple[str, ...]
    runs: tuple[RunSpec, ...]
    metric_columns: tuple[str, ...] = METRIC_COLUMNS

    @property
    def columns(self) -> tuple[str, ...]:
        """The CSV header."""
        return (*LEAD_COLUMNS, *self.parameters, *self.metric_columns)


def load_sweep(path: str | Path, metric_columns: list[str] | None = None) -> Sweep:
    """Reads and checks a sweep file and lists its runs.

    Args:
        path: The sweep YAML.
        metric_columns: The metric columns of the CSV, instead of the file's ``columns``
            (``--columns``); ``None`` keeps the file's, or :data:`METRIC_COLUMNS`.

    Returns:
        The sweep.

    Raises:
        InputError: Naming the file, the key and the problem, for every problem found.
    """
    path = Path(path)
    source = str(path)
    # The scenarios' reader and parser: bounded, and a key given twice is refused.
    document = parse_yaml(read_text(path), source)
    if not isinstance(document, dict):
        raise InputError(source, [Problem("", "must be a mapping with base, grid, random")])
    problems: list[Problem] = []
    unknown = sorted(set(document) - {"base", "set", "grid", "random", "columns"})
    for key in unknown:
        problems.append(Problem(key, "is not a sweep key (base, set, grid, random, columns)"))
    chosen = _metric_columns(document.get("columns"), metric_columns, problems)
    base_name = document.get("base")
    base = None
    if not isinstance(base_name, str) or not base_name:
        problems.append(Problem("base", "must name the base scenario file"))
    else:
        base = (path.parent / base_name).resolve()
        if not base.is_file():
            problems.append(Problem("base", f"{base_name!r} is not a file (next to the sweep)"))
    fixed = document.get("set") or []
    if not isinstance(fixed, list) or not all(isinstance(s, str) and "=" in s for s in fixed):
        problems.append(Problem("set", "must be a list of key.path=value strings"))
        fixed = []
    grid = _grid_points(document.get("grid"), problems)
    samples = _random_samples(document.get("random"), problems)
    for key in sorted(set(grid[0]) & set(samples[0])):
        problems.append(
            Problem(
                f"random.parameters.{key}",
                "is varied by grid too; a key is varied by grid or by random, not both",
            )
        )
    if not problems and len(grid) * len(samples) > MAX_RUNS:
        problems.append(
            Problem(
                "grid" if len(samples) == 1 else "random.samples",
                f"{len(grid)} grid points × {len(samples)} samples are "
                f"{len(grid) * len(samples)} runs, at most {MAX_RUNS} are accepted ({_RAISE_RUNS})",
            )
        )
    if problems:
        raise InputError(source, problems)
    parameters = tuple(dict.fromkeys([*grid[0], *samples[0]]))
    text = read_text(base)

    scenario_from_yaml(text, source=str(base), overrides=fixed)  # the base must load
    # Every axis against the scenario schema before any run (its keys, types and lengths):
    # each value the grid lists and each end of a random range, applied to the base alone.
    # A value of the right type that validation refuses fails its runs, each a row.
    refused: dict[str, Problem] = {}  # one message an axis: its first refused value
    for where, key, value in _axis_values(document):
        if where not in refused:
            problem = _axis_problem(text, str(base), fixed, where, key, value)
            if problem is not None:
                refused[where] = problem
    problems = list(refused.values())
    if problems:
        raise InputError(source, problems)
    runs = []
    for run, (point, sample) in enumerate(itertools.product(grid, samples)):
        values = {**point, **sample}
        overrides = (*fixed, *(f"{key}={value}" for key, value in values.items()))
        runs.append(RunSpec(run, values, text, str(base), overrides, chosen))
    return Sweep(
        path=path, base=base, parameters=parameters, runs=tuple(runs), metric_columns=chosen
    )


def _metric_columns(
    listed: object, given: list[str] | None, problems: list[Problem]
) -> tuple[str, ...]:
    """The metric columns a sweep writes: ``--columns``, else the file's, else the default.

    Every name must be a registered column or metric; a problem is added for each that is
    not (``--columns`` or ``columns[k]``).
    """
    key = "--columns" if given is not None else "columns"
    names = given if given is not None else listed
    if names is None:
        return METRIC_COLUMNS
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        problems.append(Problem(key, "must be a list of column names"))
        return METRIC_COLUMNS
    known = available_columns()
    for k, name in enumerate(names):
        if column_named(name) is None:
            where = key if given is not None else f"columns[{k}]"
            problems.append(Problem(where, f"{name!r} is no column; known: {', '.join(known)}"))
        elif names.index(name) != k:
            where = key if given is not None else f"columns[{k}]"
            problems.append(Problem(where, f"{name!r} is listed twice"))
    return tuple(names)


def _axis_values(document: dict) -> Iterator[tuple[str, str, str]]:
    """``(where, key, value text)`` for each value the sweep may set, once each.

    A grid's values are all listed; of a random distribution, its ends (``uniform``,
    ``integers``) or its choices: each stands for the values drawn between them.
    """
    for key, values in (document.get("grid") or {}).items():
        for text in dict.fromkeys(_value_text(v) for v in values):
            yield f"grid.{key}", str(key), text
    for key, distribution in ((document.get("random") or {}).get("parameters") or {}).items():
        ((kind, argument),) = distribution.items()
        if kind == "integers":
            argument = [argument[0], argument[1] - 1]  # the high end is excluded
        for text in dict.fromkeys(_value_text(v) for v in argument):
            yield f"random.parameters.{key}", str(key), text


def _axis_problem(
    text: str, source: str, fixed: list[str], where: str, key: str, value: str
) -> Problem | None:
    """What the schema says of setting ``key`` to ``value`` on the base scenario, if anything."""
    try:
        problems = schema_problems(text, source, [*fixed, f"{key}={value}"])
    except InputError as error:
        problems = error.problems
    if not problems:
        return None
    first = problems[0]
    said = f"{first.key}: {first.message}" if first.key else first.message
    return Problem(where, f"{value} is refused by the scenario schema ({said})")


def _value_text(value) -> str:
    """A parameter value as YAML text that reads back as exactly the same value."""
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, np.floating):
        return repr(float(value))
    if isinstance(value, np.integer):
        return str(int(value))
    return yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("...").strip()


def _grid_points(grid, problems: list[Problem]) -> list[dict[str, str]]:
    """The grid's points as ``key -> value text``, the last key varying fastest."""
    if grid is None:
        return [{}]
    if not isinstance(grid, dict) or not grid:
        problems.append(Problem("grid", "must map key paths to lists of values"))
        return [{}]
    axes = []
    seen: dict[str, str] = {}
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            problems.append(Problem(f"grid.{key}", "must be a non-empty list of values"))
            return [{}]
        name = _axis_key(f"grid.{key}", key, seen, problems)
        if name is None:
            return [{}]
        axes.append([(name, _value_text(v)) for v in values])
    points = math.prod(len(axis) for axis in axes)
    if points > MAX_RUNS:  # counted before the points are listed
        problems.append(
            Problem("grid", f"has {points} points, at most {MAX_RUNS} are accepted ({_RAISE_RUNS})")
        )
        return [{}]
    return [dict(point) for point in itertools.product(*axes)]


def _random_samples(spec, problems: list[Problem]) -> list[dict[str, str]]:
    """The random samples as ``key -> value text``, drawn from ``default_rng(seed)``."""
    if spec is None:
        return [{}]
    if not isinstance(spec, dict):
        problems.append(Problem("random", "must be a mapping with samples, seed, parameters"))
        return [{}]
    samples, seed, parameters = spec.get("samples"), spec.get("seed", 0), spec.get("parameters")
    before = len(problems)
    if not isinstance(samples, int) or isinstance(samples, bool) or samples < 1:
        problems.append(Problem("random.samples", f"must be a whole number ≥ 1, got {samples!r}"))
    elif samples > MAX_RUNS:
        problems.append(
            Problem("random.samples", f"must be at most {MAX_RUNS}, got {samples} ({_RAISE_RUNS})")
        )
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        problems.append(Problem("random.seed", f"must be a whole number ≥ 0, got {seed!r}"))
    if not isinstance(parameters, dict) or not parameters:
        problems.append(Problem("random.parameters", "must map key paths to distributions"))
        return [{}]
    draws = []
    seen: dict[str, str] = {}
    for key, distribution in parameters.items():
        where = f"random.parameters.{key}"
        name = _axis_key(where, key, seen, problems)
        if name is None:
            continue
        if not isinstance(distribution, dict) or len(distribution) != 1:
            problems.append(Problem(where, f"must be one of {{{', '.join(DISTRIBUTIONS)}: …}}"))
            continue
        ((kind, argument),) = distribution.items()
        if kind not in DISTRIBUTIONS:
            problems.append(Problem(where, f"{kind!r} is not one of {', '.join(DISTRIBUTIONS)}"))
        elif kind == "choice" and not (isinstance(argument, list) and argument):
            problems.append(Problem(f"{where}.choice", "must be a non-empty list"))
        elif kind in ("uniform", "integers") and not _is_range(argument, kind == "integers"):
            problems.append(Problem(f"{where}.{kind}", "must be [low, high] with low < high"))
        else:
            draws.append((name, kind, argument))
    if len(problems) > before:
        return [{}]
    rng = np.random.default_rng(seed)
    result = []
    for _ in range(samples):
        sample = {}
        for key, kind, argument in draws:
            if kind == "uniform":
                value = float(rng.uniform(argument[0], argument[1]))
            elif kind == "integers":
                value = int(rng.integers(argument[0], argument[1]))
            else:
                value = argument[int(rng.integers(len(argument)))]
            sample[key] = _value_text(value)
        result.append(sample)
    return result


def _axis_key(where: str, key, seen: dict[str, str], problems: list[Problem]) -> str | None:
    """A varied key's canonical spelling; ``None`` (with a problem) if bad or given twice.

    Args:
        where: The key's place in the sweep file, for messages.
        key: The key as written.
        seen: Canonical keys met so far in this section, to the spelling they had.
        problems: Where a problem goes.
    """
    name = canonical_key(key) if isinstance(key, str) else None
    if name is None:
        problems.append(
            Problem(where, "is not a key path (names joined by '.', list entries as [0])")
        )
        return None
    if name in seen:
        problems.append(
            Problem(where, f"is {seen[name]!r} again (both are {name}); vary a key once")
        )
        return None
    seen[name] = str(key)
    return name


def _is_range(argument, integers: bool) -> bool:
    if not isinstance(argument, list) or len(argument) != 2:
        return False
    kinds = (int,) if integers else (int, float)
    if not all(isinstance(v, kinds) and not isinstance(v, bool) for v in argument):
        return False
    return math.isfinite(argument[0]) and math.isfinite(argument[1]) and argument[0] < argument[1]


def run_one(spec: RunSpec) -> dict[str, str]:
    """Simulates one run and returns its CSV row (never raises: a failure is a row).

    Args:
        spec: The run.

    Returns:
        The row, ``column -> text``.
    """
    try:
        scenario = scenario_from_yaml(spec.scenario_text, spec.source, spec.overrides)
        return _row(spec, simulate(scenario).metrics)
    except Exception as error:  # noqa: BLE001 (a failed run is recorded, not raised)
        return _failed_row(spec, f"{type(error).__name__}: {error}")


def run_batch(specs: list[RunSpec]) -> list[dict[str, str]]:
    """Simulates runs side by side in one batch and returns their rows (never raises).

    Each row is the one :func:`run_one` gives for its run. When the batch fails in any way
    (a member diverges, the runs cannot share a batch after all, memory runs out), every
    run is done again alone: a failing run then fails with its own error, as it does
    unbatched, and the others keep their rows.

    Args:
        specs: The runs, meant to share a :func:`usv_drake.wiring.batched.batch_key`.

    Returns:
        Their rows, in order.
    """
    if len(specs) == 1:
        return [run_one(specs[0])]
    try:
        scenarios = [scenario_from_yaml(s.scenario_text, s.source, s.overrides) for s in specs]
        results = simulate_batch(scenarios)
        return [_row(spec, result.metrics) for spec, result in zip(specs, results, strict=True)]
    except Exception:  # noqa: BLE001 (each run again alone, each recorded as it does)
        return [run_one(spec) for spec in specs]


def _row(spec: RunSpec, metrics: RunMetrics) -> dict[str, str]:
    row = {"run": str(spec.run), "status": "ok", "error": "", **spec.values}
    row.update({column.name: column.csv(metrics) for column in columns(spec.columns)})
    return row


def run_batch_with_plugins(specs: list[RunSpec], plugins: tuple[str, ...]) -> list[dict[str, str]]:
    """:func:`run_batch` in a worker that first loads the plug-ins the sweep was given."""
    try:
        load_plugins(plugins)
    except PluginError as error:
        return [_failed_row(spec, f"PluginError: {error}") for spec in specs]
    return run_batch(specs)


def _failed_row(spec: RunSpec, error: str) -> dict[str, str]:
    return {
        "run": str(spec.run),
        "status": "failed",
        "error": error.replace("\n", "; "),
        **spec.values,
    }


def plan_batches(specs: list[RunSpec], workers: int) -> list[list[RunSpec]]:
    """The runs in batches: runs with equal batch keys together, every other run alone.

    Each run's scenario is loaded here to read its key; a run that does not load (it will
    fail as a row) or cannot be batched is a batch of its own. Batches are bounded by
    :func:`usv_drake.studies.batching.batch_size` and by the vessel-steps they log.

    Args:
        specs: The runs to do.
        workers: The workers that will share them.

    Returns:
        The batches, each a list of runs.
    """
    keys: list[str | None] = []
    samples: list[int] = []
    for spec in specs:
        try:
            scenario = scenario_from_yaml(spec.scenario_text, spec.source, spec.overrides)
            key = batch_key(scenario)
            vessel_steps = len(scenario.vessels) * (scenario.steps + 1)
        except Exception:  # noqa: BLE001 (the run fails in its worker, with its row)
            key, vessel_steps = None, 0
        keys.append(key)
        samples.append(vessel_steps)
    return in_batches(specs, keys, batch_size(len(specs), workers), samples)


def _planned(specs: list[RunSpec], workers: int, batch: bool) -> Iterator[list[RunSpec]]:
    """The batches to run, planned on first use (loading every run takes a while)."""
    yield from plan_batches(specs, workers) if batch else ([spec] for spec in specs)


# --- The CSV: append as runs finish, resume, and a final sort. ---


def finished_rows(csv_path: Path, sweep: Sweep) -> dict[int, dict[str, str]]:
    """The rows a previous, interrupted run of this sweep left, by run id.

    The file is checked first and changed only once it is known to be this sweep's CSV:
    then a line cut short by a kill (no final newline) is dropped, and the file truncated
    to its last complete line, so appending can go on.

    Args:
        csv_path: The CSV (may not exist).
        sweep: The sweep it must belong to.

    Returns:
        Finished runs.

    Raises:
        InputError: When the file is not this sweep's CSV (other columns or values).
    """
    if not csv_path.exists():
        return {}
    data = csv_path.read_bytes()
    complete = data[: data.rfind(b"\n") + 1]
    try:
        text = complete.decode("utf-8")
    except UnicodeDecodeError:
        text = None
    header = text.split("\n", 1)[0].strip().split(",") if text else []
    cut_header = not complete and ",".join(sweep.columns).encode("utf-8").startswith(data)
    if (
        text is None
        or (complete and tuple(header) != sweep.columns)
        or (data and not complete and not cut_header)
    ):
        raise InputError(
            str(csv_path),
            [Problem("", "has other columns than this sweep's; choose another --out or --force")],
        )
    finished = {}
    by_id = {spec.run: spec for spec in sweep.runs}
    for row in csv.DictReader(io.StringIO(text)):
        run = int(row["run"]) if (row.get("run") or "").isdigit() else None
        spec = by_id.get(run)
        if spec is None or any(row.get(k) != v for k, v in spec.values.items()):
            raise InputError(
                str(csv_path),
                [
                    Problem(
                        f"run {row.get('run')}",
                        "does not match this sweep's run; use --force to restart",
                    )
                ],
            )
        finished[run] = row
    if len(complete) != len(data):
        descriptor = os.open(csv_path, os.O_WRONLY | os.O_CLOEXEC | os.O_NOFOLLOW)
        try:
            os.ftruncate(descriptor, len(complete))
        finally:
            os.close(descriptor)
    return finished


def is_sweep_csv(path: Path, metric_columns: tuple[str, ...] = METRIC_COLUMNS) -> bool:
    """Whether ``path`` is a CSV a sweep wrote (its header: run, status, error, ..., metrics).

    ``metric_columns``: the metric columns its header ends in.
    """
    try:
        with open(path, "rb") as stream:
            first = stream.readline(1 << 16)
    except OSError:
        return False
    try:
        header = tuple(first.decode("utf-8").rstrip("\n").split(","))
    except UnicodeDecodeError:
        return False
    lead, metrics = len(LEAD_COLUMNS), len(metric_columns)
    return (
        first.endswith(b"\n")
        and header[:lead] == LEAD_COLUMNS
        and header[len(header) - metrics :] == tuple(metric_columns)
    )


class CsvAppender:
    """Appends rows to the sweep CSV, each flushed as soon as its run finishes."""

    def __init__(self, csv_path: Path, columns: tuple[str, ...]):
        new = not csv_path.exists() or csv_path.stat().st_size == 0
        csv_path.parent.mkdir(parents=True, exist_ok=True)
        # Never through a link put at the CSV's name after the destination was checked.
        flags = os.O_WRONLY | os.O_APPEND | os.O_CREAT | os.O_CLOEXEC | os.O_NOFOLLOW
        descriptor = os.open(csv_path, flags, 0o666)
        self._stream = open(descriptor, "a", encoding="utf-8", newline="")  # noqa: SIM115
        self._writer = csv.DictWriter(self._stream, fieldnames=columns, lineterminator="\n")
        if new:
            self._writer.writeheader()
            self._flush()

    def _flush(self) -> None:
        self._stream.flush()
        os.fsync(self._stream.fileno())

    def write(self, rows: list[dict[str, str]]) -> None:
        """Appends rows (a run's, or a batch's) and makes them durable."""
        self._writer.writerows(rows)
        self._flush()

    def close(self) -> None:
        """Closes the file."""
        self._stream.close()


def write_sorted(csv_path: Path, columns: tuple[str, ...], rows: list[dict[str, str]]) -> None:
    """Rewrites the CSV with its rows in run order (atomically)."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for row in sorted(rows, key=lambda r: int(r["run"])):
        writer.writerow(row)
    write_atomically(csv_path, buffer.getvalue())


# --- Executors: where runs happen. Each yields a batch's rows as the batch finishes. ---


def process_pool_rows(
    batches: Iterable[list[RunSpec]], workers: int, runs_per_worker: int
) -> Iterator[list[dict[str, str]]]:
    """Runs on local worker processes, each replaced by a fresh one after ``runs_per_worker``.

    Each worker gets one batch at a time over its own pipe, so the parent always knows
    what a worker is doing: a worker that dies (a crash in native code) has its run
    recorded as failed, and a new worker takes its place; a batch's members are done again
    one by one, each by a worker of its own turn, so only the run that kills its worker
    fails. (``ProcessPoolExecutor``'s own ``max_tasks_per_child`` deadlocks on Python
    3.12.1 when it replaces workers.)

    The workers are started before ``batches`` is read, so a lazy plan is made while they
    import Drake.

    Args:
        batches: The runs to do, in batches (see :func:`run_batch`; one run is a batch of one).
        workers: Number of worker processes.
        runs_per_worker: Batches after which a worker process is replaced by a fresh one
            (a batch is one diagram, as a run alone is).

    Yields:
        Each batch's rows, in the order batches finish.
    """
    context = multiprocessing.get_context("spawn")
    plugins = loaded_plugins()  # a fresh interpreter loads what this one was given
    busy: dict = {}  # connection -> [process, batch being run, batches done]
    idle: list = []  # (connection, process) of workers started before there was work

    def new_worker() -> tuple:
        parent, child = context.Pipe()
        process = context.Process(target=_worker_loop, args=(child, plugins), daemon=True)
        with quiet_start():  # Ctrl-C is the parent's: no traceback from a worker
            process.start()
        child.close()
        return parent, process

    def start_worker(batch: list[RunSpec]) -> None:
        parent, process = idle.pop() if idle else new_worker()
        parent.send(batch)
        busy[parent] = [process, batch, 0]

    try:
        idle.extend(new_worker() for _ in range(workers))
        pending = deque(batches)
        while pending or busy:
            while pending and len(busy) < workers:
                start_worker(pending.popleft())
            sentinels = {entry[0].sentinel: connection for connection, entry in busy.items()}
            for ready in wait([*busy, *sentinels]):
                connection = sentinels.get(ready, ready)
                if connection not in busy:
                    continue  # already handled through its pipe
                process, batch, done = busy[connection]
                try:
                    rows = connection.recv()
                except (EOFError, OSError):
                    process.join()
                    del busy[connection]
                    if len(batch) > 1:  # which member killed it? each alone says
                        pending.extendleft([spec] for spec in reversed(batch))
                        continue
                    died = f"the worker process died (exit code {process.exitcode})"
                    yield [_failed_row(batch[0], died)]
                    continue
                yield rows
                done += 1
                if done < runs_per_worker and pending:
                    next_batch = pending.popleft()
                    connection.send(next_batch)
                    busy[connection] = [process, next_batch, done]
                else:
                    connection.send(None)
                    process.join()
                    connection.close()
                    del busy[connection]
    finally:
        for process in [entry[0] for entry in busy.values()] + [p for _, p in idle]:
            process.terminate()
            process.join()


def _worker_loop(connection, plugins: tuple[str, ...] = ()) -> None:
    """A worker process: runs the batches arriving on its pipe until told to stop (``None``).

    It loads the plug-ins its parent loaded first, so that the runs name the same entries.
    """
    ignore_interrupts()
    load_plugins(plugins)
    while True:
        batch = connection.recv()
        if batch is None:
            return
        connection.send(run_batch(batch))


def dask_rows(
    batches: list[list[RunSpec]], address: str | None, workers: int
) -> Iterator[list[dict[str, str]]]:
    """Runs on a Dask cluster (a local one of ``workers`` processes when no address).

    Args:
        batches: The runs to do, in batches (see :func:`run_batch`).
        address: The scheduler, e.g. ``tcp://10.0.0.5:8786``; ``None`` starts a local
            cluster for the sweep's duration.
        workers: Worker processes of the local cluster.

    Yields:
        Each batch's rows, in the order batches finish.
    """
    try:
        from distributed import Client, LocalCluster, as_completed  # noqa: PLC0415 (an optional extra)
    except ImportError:
        raise InputError(
            "--executor", [Problem("dask", "needs the dask extra: pip install 'usv_drake[dask]'")]
        ) from None
    cluster = None
    if address is None:
        with quiet_start():  # Ctrl-C is the sweep's: the cluster's processes do not see it
            cluster = _local_cluster(LocalCluster, workers)
        address = cluster.scheduler_address
    try:
        with Client(address, timeout=CONNECT_SECONDS) as client:
            plugins = loaded_plugins()
            futures = [
                client.submit(run_batch_with_plugins, batch, plugins, pure=False)
                for batch in batches
            ]
            for future in as_completed(futures):
                yield future.result()
    finally:
        if cluster is not None:
            cluster.close(timeout=CLOSE_SECONDS)


#: Seconds to reach a Dask scheduler before the sweep gives up.
CONNECT_SECONDS = 10

#: Seconds the local cluster is given to close (a stopped sweep ends within seconds).
CLOSE_SECONDS = 2


def _local_cluster(LocalCluster, workers: int):  # noqa: N803 (the class, imported late)
    """A local Dask cluster of ``workers`` single-threaded processes.

    Its logs are silenced: a failed run is a row of the CSV, and a stopped sweep ends in
    one line, not in the screens of tracebacks its workers log as the scheduler goes.
    """
    return LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        silence_logs=logging.CRITICAL,
    )


# --- The whole sweep. ---


@dataclass
class SweepSummary:
    """What a sweep did.

    Attributes:
        total: Runs in the sweep.
        skipped: Runs already finished by an earlier, interrupted attempt.
        done: Runs done now.
        failed: Runs (of all) recorded as failed.
        seconds: Wall time of this attempt.
    """

    total: int
    skipped: int
    done: int
    failed: int
    seconds: float


def run_sweep(
    sweep: Sweep,
    csv_path: Path,
    *,
    executor: str = "process",
    workers: int | None = None,
    runs_per_worker: int = 20,
    address: str | None = None,
    retry_failed: bool = False,
    batch: bool = True,
    progress: Callable[[int, int, int], None] | None = None,
) -> SweepSummary:
    """Runs every run of a sweep that the CSV does not hold yet.

    Args:
        sweep: The sweep.
        csv_path: Where rows go (appended as runs finish; sorted when all are done).
        executor: ``process`` (local worker processes) or ``dask``.
        workers: Worker processes (default: the machine's cores).
        runs_per_worker: Runs after which a local worker process is replaced (a batch
            counts as one).
        address: The Dask scheduler's address (``None``: a local cluster).
        retry_failed: Run again the runs an earlier attempt recorded as failed.
        batch: Run the runs that can share a batch side by side (:func:`plan_batches`);
            the rows are the same either way.
        progress: Called as ``progress(finished, total, failed)`` after every run alone and
            every batch.

    Returns:
        The summary.
    """
    start = time.perf_counter()
    workers = workers or os.cpu_count() or 1
    finished = finished_rows(csv_path, sweep)
    if retry_failed:
        finished = {run: row for run, row in finished.items() if row["status"] == "ok"}
        write_sorted(csv_path, sweep.columns, list(finished.values()))
    todo = [spec for spec in sweep.runs if spec.run not in finished]
    rows = dict(finished)
    failed = sum(row["status"] != "ok" for row in rows.values())
    if progress:
        progress(len(rows), len(sweep.runs), failed)
    if todo:
        if executor not in ("process", "dask"):
            raise InputError("--executor", [Problem(executor, "must be process or dask")])
        batches = _planned(todo, workers, batch)
        if executor == "process":
            stream = process_pool_rows(batches, min(workers, len(todo)), runs_per_worker)
        else:
            stream = dask_rows(batches, address, workers)
        appender = CsvAppender(csv_path, sweep.columns)
        try:
            for done in stream:
                appender.write(done)
                for row in done:
                    rows[int(row["run"])] = row
                    failed += row["status"] != "ok"
                if progress:
                    progress(len(rows), len(sweep.runs), failed)
        finally:
            appender.close()
    write_sorted(csv_path, sweep.columns, list(rows.values()))
    return SweepSummary(
        total=len(sweep.runs),
        skipped=len(finished),
        done=len(todo),
        failed=failed,
        seconds=time.perf_counter() - start,
    )


def progress_callback(bar: ProgressBar) -> Callable[[int, int, int], None]:
    """Adapts the shared progress bar to :func:`run_sweep`'s ``progress(finished, total, failed)``.

    Args:
        bar: A bar whose total is the number of runs (label ``runs``).

    Returns:
        The callback; it ends the bar's line once every run is finished.
    """

    def report(finished: int, total: int, failed: int) -> None:
        bar.update(finished, note=f"{failed} failed")
        if finished >= total:
            bar.close()

    return report
