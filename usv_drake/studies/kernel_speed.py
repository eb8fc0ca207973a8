"""What the portable kernels of ``model.ieee_math`` cost, beside ``math`` and NumPy.

Float forms: µs per call over prepared typical arguments, the least of many rounds (a
call's cost includes Python's call overhead, as the per-vessel laws pay it). Array forms:
µs per call on 1000 elements, and ms on 10⁶, beside the NumPy ufunc.
"""

import math
import random
import time
from collections.abc import Callable

import numpy as np

from usv_drake.model import ieee_math

#: Arguments per timed round of a float form, and rounds (the least is kept). Short rounds
#: (about a millisecond) so that, on a shared machine, some round runs unpreempted.
FLOAT_CALLS = 500
FLOAT_ROUNDS = 200
ARRAY_ROUNDS = 50

#: The array lengths timed, with each one's unit (its scale, its name) and rounds.
ARRAY_SIZES = ((1000, 1e6, "µs", ARRAY_ROUNDS), (10**6, 1e3, "ms", 3))

_PI = math.pi

#: name -> (the ``math`` or builtin reference, the NumPy ufunc, argument ranges).
FLOAT_CASES: dict[str, tuple[Callable, Callable, tuple[tuple[float, float], ...]]] = {
    "sin": (math.sin, np.sin, ((-_PI, _PI),)),
    "cos": (math.cos, np.cos, ((-_PI, _PI),)),
    "atan2": (math.atan2, np.arctan2, ((-10.0, 10.0), (-10.0, 10.0))),
    "exp": (math.exp, np.exp, ((-10.0, 10.0),)),
    "expm1": (math.expm1, np.expm1, ((-1.0, 1.0),)),
    "log": (math.log, np.log, ((0.01, 100.0),)),
    "tanh": (math.tanh, np.tanh, ((-3.0, 3.0),)),
    "hypot": (math.hypot, np.hypot, ((-10.0, 10.0), (-10.0, 10.0))),
    "acos": (math.acos, np.arccos, ((-1.0, 1.0),)),
    "maximum": (max, np.maximum, ((0.0, 1.0), (0.0, 1.0))),
}


def _least_per_call(function: Callable, arguments: list[tuple[float, ...]], rounds: int) -> float:
    least = math.inf
    for _ in range(rounds):
        start = time.perf_counter()
        for args in arguments:
            function(*args)
        least = min(least, time.perf_counter() - start)
    return least / len(arguments) * 1e6


def _least(function: Callable, args: tuple[np.ndarray, ...], rounds: int) -> float:
    least = math.inf
    for _ in range(rounds):
        start = time.perf_counter()
        function(*args)
        least = min(least, time.perf_counter() - start)
    return least


def float_form_table(seed: int = 1) -> str:
    """The float forms' µs per call beside ``math``'s and NumPy's on a float (Markdown)."""
    rng = random.Random(seed)
    lines = [
        "| function | ieee_math (µs/call) | math (µs/call) | NumPy on a float (µs/call) |",
        "|---|---:|---:|---:|",
    ]
    for name, (reference, ufunc, ranges) in FLOAT_CASES.items():
        arguments = [tuple(rng.uniform(*r) for r in ranges) for _ in range(FLOAT_CALLS)]
        ours = _least_per_call(getattr(ieee_math, name), arguments, FLOAT_ROUNDS)
        theirs = _least_per_call(reference, arguments, FLOAT_ROUNDS)
        numpy = _least_per_call(ufunc, arguments, FLOAT_ROUNDS)
        lines.append(f"| {name} | {ours:.2f} | {theirs:.3f} | {numpy:.2f} |")
    return "\n".join(lines) + "\n"


def array_form_table(seed: int = 0) -> str:
    """The array forms' time on 1000 and 10⁶ elements beside NumPy's ufuncs (Markdown)."""
    rng = np.random.default_rng(seed)
    header = ["function"]
    for size, _, unit, _ in ARRAY_SIZES:
        header += [f"ieee_math, {size} ({unit})", f"NumPy, {size} ({unit})"]
    lines = ["| " + " | ".join(header) + " |", "|---|" + "---:|" * (len(header) - 1)]
    for name, (_, ufunc, ranges) in FLOAT_CASES.items():
        if name == "maximum":
            continue
        ours = getattr(ieee_math, name + "_array")
        row = [name]
        for size, scale, _, rounds in ARRAY_SIZES:
            args = tuple(rng.uniform(low, high, size) for low, high in ranges)
            row += [
                f"{_least(ours, args, rounds) * scale:.1f}",
                f"{_least(ufunc, args, rounds) * scale:.1f}",
            ]
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"
