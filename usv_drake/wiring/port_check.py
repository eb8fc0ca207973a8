"""A user's controller or vessel model checked against the port conventions, before wiring.

The fleet connects its systems' ports by name (``usv_drake.scenario.controller`` lists the
conventions). A port misnamed or of the wrong size in a user's pair or model is the user's
mistake: it is reported as bad input (exit 2) naming the pair or model, the system, the
port the fleet expected and the ports the system has, instead of surfacing later as Drake's
``RuntimeError`` from ``Connect``.
"""

import difflib
from dataclasses import dataclass

from pydrake.systems.framework import InputPort, OutputPort, System

from usv_drake.errors import InputError, Problem


@dataclass(frozen=True)
class Expected:
    """A port the fleet connects.

    Attributes:
        name: Its name.
        size: Its size (``None``: any).
        meaning: What it carries, for the message (``[vx, vy]``).
        required: Whether the system must have it (else it is connected when present).
        output: An output port (else an input).
    """

    name: str
    size: int | None
    meaning: str
    required: bool = False
    output: bool = False


def _ports(system: System, output: bool) -> dict[str, int]:
    """The system's input (or output) ports by name, with their sizes (0: abstract)."""
    count = system.num_output_ports() if output else system.num_input_ports()
    found = {}
    for k in range(count):
        port = system.get_output_port(k) if output else system.get_input_port(k)
        found[port.get_name()] = _size(port)
    return found


def _size(port: InputPort | OutputPort) -> int:
    try:
        return port.size()
    except RuntimeError:  # an abstract-valued port has no size
        return 0


def port_problems(system: System, expected: list[Expected], owner: str, key: str) -> list[Problem]:
    """Everything about ``system``'s ports that breaks the conventions ``expected`` lists.

    Args:
        system: The user's (or a built-in) system.
        expected: The ports the fleet connects to it.
        owner: Who made it, for the message (``controller pair 'my_pair', follower_3``).
        key: The scenario key that chose the maker (``controller``, ``plant``).

    Returns:
        One problem per missing required port and per port of the wrong size.
    """
    problems = []
    for port in expected:
        kind = "output" if port.output else "input"
        have = _ports(system, port.output)
        if port.name not in have:
            if not port.required:
                continue
            close = difflib.get_close_matches(port.name, list(have), n=1, cutoff=0.5)
            found = f"found {close[0]!r}" if close else "found none like it"
            listed = ", ".join(repr(n) for n in have) or "none"
            problems.append(
                Problem(
                    key,
                    f"{owner}: no {kind} port named {port.name!r}; {found} (its {kind} ports: "
                    f"{listed}); the fleet expects {kind} {port.name!r}{_of_size(port.size)} "
                    f"({port.meaning})",
                )
            )
        elif port.size is not None and have[port.name] != port.size:
            problems.append(
                Problem(
                    key,
                    f"{owner}: {kind} port {port.name!r} has size {have[port.name]}; the fleet "
                    f"expects {port.size} ({port.meaning})",
                )
            )
    return problems


def _of_size(size: int | None) -> str:
    return "" if size is None else f" of size {size}"


def require_ports(system: System, expected: list[Expected], owner: str, key: str) -> None:
    """Raises :class:`InputError` with :func:`port_problems`, when there are any.

    The error's source is empty: the command line puts the scenario file there.
    """
    problems = port_problems(system, expected, owner, key)
    if problems:
        raise InputError("", problems)


def port_owner(key: str, value: str, system_name: str) -> str:
    """``controller pair 'paper', follower_3``: who made a system, for messages."""
    what = {"controller": "controller pair", "plant": "vessel model"}.get(key, key)
    return f"{what} {value!r}, {system_name}"
