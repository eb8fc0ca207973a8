"""``run.json``: what ran, with what, and what it left that the CSV does not hold.

An output folder's ``run.json`` keeps

- ``scenario``: the scenario as it ran, every value resolved (after ``--set``, with the
  generators expanded and the defaults filled in; :mod:`usv_drake.scenario.resolved`);
- ``scenario_file``: the file it was loaded from, and ``scenario_folder``, where a
  ``controller: module:attr`` was looked up;
- ``command``: the command line, and ``run``: the options that shaped the run (``steps``,
  ``stop_at_goal``);
- ``versions``: usv_drake, Drake, NumPy, matplotlib and Python, ``platform``, and
  ``git_commit`` (with ``git_dirty``) when the package runs from a git checkout;
- ``result``: what a :class:`SimulationResult` holds beyond ``trajectory.csv`` (the leader,
  the escapes, the safety filter's events), so that :func:`usv_drake.load_result` rebuilds
  the result exactly.
"""

import json
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import numpy as np

from usv_drake.analysis.result import SimulationResult
from usv_drake.outputs.files import write_atomically
from usv_drake.scenario.resolved import scenario_document
from usv_drake.scenario.schema import Scenario

#: The file's name in an output folder.
RUN_RECORD = "run.json"

#: Bumped when the file's layout changes in a way older readers cannot take.
FORMAT_VERSION = 1

_PACKAGE_ROOT = Path(__file__).resolve().parents[2]


def versions() -> dict[str, str]:
    """The versions of the package and of what it runs on."""
    found = {}
    for label, distribution in (
        ("usv_drake", "usv_drake"),
        ("drake", "drake"),
        ("numpy", "numpy"),
        ("matplotlib", "matplotlib"),
    ):
        try:
            found[label] = metadata.version(distribution)
        except metadata.PackageNotFoundError:
            found[label] = "unknown"
    found["numpy"] = np.__version__  # the one imported, whatever the metadata says
    found["python"] = platform.python_version()
    return found


def git_state(root: Path = _PACKAGE_ROOT) -> dict[str, object]:
    """The commit of the checkout the package runs from, and whether it has changes.

    Returns:
        ``{"git_commit": sha, "git_dirty": bool}``, or ``{}`` when the package is not in a
        git checkout (an installed wheel) or git is not there.
    """
    if not (root / ".git").exists():
        return {}
    try:
        commit = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
        status = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return {}
    return {"git_commit": commit, "git_dirty": bool(status.strip())}


def run_record(
    result: SimulationResult,
    command: list[str],
    scenario_file: str | None = None,
    options: dict | None = None,
) -> dict:
    """The content of ``run.json`` for a finished run.

    Args:
        result: The run.
        command: The command line (``["usv-drake", "run", …]``).
        scenario_file: The scenario file it was loaded from.
        options: The options that shaped the run (``steps``, ``stop_at_goal`` …).

    Returns:
        The mapping written as JSON.
    """
    record = study_record(result.scenario, command, scenario_file, options)
    events = result.filter_events
    return {
        **record,
        "result": {
            "leader": int(result.leader),
            "escape_steps": [int(k) for k in result.escape_steps],
            "escapes": None if result.escapes is None else dict(result.escapes),
            "filter_events": None
            if events is None
            else {stage: [[int(k), name] for k, name in pairs] for stage, pairs in events.items()},
        },
    }


def study_record(
    scenario: Scenario,
    command: list[str],
    scenario_file: str | None = None,
    options: dict | None = None,
) -> dict:
    """``run.json`` of a folder that holds a study of a scenario rather than one run.

    The keys of :func:`run_record` but ``result`` (``compare`` writes it).

    Args:
        scenario: The scenario as loaded (after ``--set``).
        command: The command line.
        scenario_file: The scenario file it was loaded from.
        options: The options that shaped the study.

    Returns:
        The mapping written as JSON.
    """
    folder = str(Path(scenario_file).resolve().parent) if scenario_file else None
    return {
        "format": FORMAT_VERSION,
        "command": list(command),
        "scenario_file": scenario_file,
        "scenario_folder": folder,
        "run": dict(options or {}),
        "versions": versions(),
        "platform": platform.platform(),
        **git_state(),
        "scenario": scenario_document(scenario),
    }


def write_record(path: Path, record: dict) -> None:
    """Writes a ``run.json`` mapping to ``path`` atomically."""
    write_atomically(path, json.dumps(record, indent=2, allow_nan=False) + "\n")


def command_line(given: list[str] | None) -> list[str]:
    """The command line as given, or this process's (``sys.argv``)."""
    return list(given) if given is not None else [Path(sys.argv[0]).name, *sys.argv[1:]]


def write_run_record(
    result: SimulationResult,
    path: Path,
    command: list[str] | None = None,
    scenario_file: str | None = None,
    options: dict | None = None,
) -> None:
    """Writes :func:`run_record` as JSON to ``path`` atomically.

    Args:
        result: The run.
        path: The file (``<folder>/run.json``).
        command: The command line; ``None`` takes this process's (``sys.argv``).
        scenario_file: The scenario file it was loaded from.
        options: The options that shaped the run.
    """
    write_record(path, run_record(result, command_line(command), scenario_file, options))
