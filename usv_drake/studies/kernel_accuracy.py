"""How far the portable kernels of ``model.ieee_math`` are from the correct value.

For each function: random inputs from mixed distributions (uniform over the ranges a
simulation uses, log-uniform magnitudes over the whole exponent range with both signs, the
neighbourhoods of hard cases) plus a table of edge cases; the error of the float form in ulps
of the correctly rounded result, measured against mpmath at 128 bits; and whether the array
form returned the same bits as the float form on every input. Where mpmath has no real value
to give (NaN, infinities, signed zeros, outside the domain) the float form's bits must be
C99's, as NumPy's C-library fallbacks return them.

mpmath is an optional dependency (the ``test`` extra); the study says how to install it.
"""

import math
from collections.abc import Callable, Iterator
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from usv_drake.model import ieee_math

#: Inputs per mpmath task: large enough that a task outweighs its pickling.
CHUNK = 4000

#: The most inputs per function that one run may ask for (a bound on work).
MAX_SAMPLES = 100_000_000

#: Working precision of the reference values (bits).
REFERENCE_BITS = 128

INSTALL_HINT = "pip install mpmath==1.4.1  (or: pip install -e '.[test]')"


class MissingMpmathError(RuntimeError):
    """mpmath is not installed; the message says how to install it."""


def require_mpmath():
    """The ``mpmath`` module, or :class:`MissingMpmathError` saying how to install it."""
    try:
        import mpmath  # noqa: PLC0415 (an optional extra)
    except ImportError:
        raise MissingMpmathError(f"the kernel study needs mpmath: {INSTALL_HINT}") from None
    return mpmath


@dataclass(frozen=True)
class Kernel:
    """One function under study.

    Attributes:
        name: Its name in ``ieee_math``.
        arity: 1 or 2.
        reference: The mpmath function's name.
        sample: ``sample(rng, n)`` -> a tuple of ``arity`` float64 arrays of ``n`` inputs.
        edges: Edge-case inputs (tuples of ``arity`` floats).
        numpy_name: NumPy's ufunc of the same function, the C99 reference of special values.
    """

    name: str
    arity: int
    reference: str
    sample: Callable[[np.random.Generator, int], tuple[np.ndarray, ...]]
    edges: tuple[tuple[float, ...], ...]
    numpy_name: str


def _random_bits(rng: np.random.Generator, n: int, signed: bool = True) -> np.ndarray:
    """Floats whose bits are uniform over every finite float: log-uniform magnitudes."""
    bits = rng.integers(0, 0x7FF0000000000000, size=n, dtype=np.int64)
    x = bits.view(np.float64)
    if signed:
        x = np.where(rng.random(n) < 0.5, -x, x)
    return x


def _log_uniform(rng: np.random.Generator, n: int, low: int, high: int) -> np.ndarray:
    """Magnitudes ``2**e·m`` with ``e`` uniform in ``[low, high)``, both signs."""
    x = np.ldexp(rng.uniform(1.0, 2.0, n), rng.integers(low, high, n))
    return np.where(rng.random(n) < 0.5, -x, x)


def _mix(rng: np.random.Generator, n: int, parts: list[tuple[float, Callable]]) -> np.ndarray:
    """``n`` inputs drawn from weighted parts (each ``part(rng, size)``), shuffled."""
    sizes = [int(n * weight) for weight, _ in parts]
    sizes[0] += n - sum(sizes)
    x = np.concatenate([part(rng, size) for (_, part), size in zip(parts, sizes, strict=True)])
    return rng.permutation(x)


def _uniform(low: float, high: float) -> Callable:
    return lambda rng, n: rng.uniform(low, high, n)


def _sample_trig(rng, n):
    near_quadrants = lambda r, k: r.integers(-(10**6), 10**6, k) * (math.pi / 2)  # noqa: E731
    return (
        _mix(
            rng,
            n,
            [
                (0.3, _uniform(-math.pi, math.pi)),
                (0.2, _uniform(-10.0, 10.0)),
                (0.1, _uniform(-1e5, 1e5)),
                (0.1, near_quadrants),
                (0.1, _uniform(-(2.0**30), 2.0**30)),
                (0.2, _random_bits),
            ],
        ),
    )


def _sample_exp(rng, n):
    return (
        _mix(
            rng,
            n,
            [
                (0.3, _uniform(-10.0, 10.0)),
                (0.3, _uniform(-745.2, 709.8)),
                (0.1, _uniform(-1.0, 1.0)),
                (0.1, lambda r, k: _log_uniform(r, k, -60, 0)),
                (0.2, _random_bits),
            ],
        ),
    )


def _sample_expm1(rng, n):
    return (
        _mix(
            rng,
            n,
            [
                (0.25, _uniform(-1.0, 1.0)),
                (0.2, _uniform(-10.0, 10.0)),
                (0.2, _uniform(-40.0, 710.0)),
                (0.25, lambda r, k: _log_uniform(r, k, -60, 10)),
                (0.1, _random_bits),
            ],
        ),
    )


def _sample_log(rng, n):
    return (
        _mix(
            rng,
            n,
            [
                (0.3, lambda r, k: _random_bits(r, k, signed=False)),
                (0.2, _uniform(0.5, 2.0)),
                (0.2, lambda r, k: 1.0 + _log_uniform(r, k, -53, -1)),
                (0.2, _uniform(0.0, 100.0)),
                (0.1, _random_bits),
            ],
        ),
    )


def _sample_tanh(rng, n):
    return (
        _mix(
            rng,
            n,
            [
                (0.3, _uniform(-3.0, 3.0)),
                (0.2, _uniform(-25.0, 25.0)),
                (0.2, _uniform(-1.0, 1.0)),
                (0.3, lambda r, k: _log_uniform(r, k, -60, 6)),
            ],
        ),
    )


def _sample_acos(rng, n):
    return (
        _mix(
            rng,
            n,
            [
                (0.4, _uniform(-1.0, 1.0)),
                (
                    0.3,
                    lambda r, k: np.copysign(
                        1.0 - np.abs(_log_uniform(r, k, -53, -1)), r.random(k) - 0.5
                    ),
                ),
                (0.2, lambda r, k: _log_uniform(r, k, -80, -1)),
                (0.1, _uniform(-0.5, 0.5)),
            ],
        ),
    )


def _sample_atan(rng, n):
    return (
        _mix(
            rng,
            n,
            [
                (0.4, _uniform(-10.0, 10.0)),
                (0.2, _uniform(-3.0, 3.0)),
                (0.4, _random_bits),
            ],
        ),
    )


def _pairs(rng, n, parts) -> tuple[np.ndarray, np.ndarray]:
    """Pairs drawn from weighted parts (each ``part(rng, size)`` -> two arrays), shuffled."""
    sizes = [int(n * weight) for weight, _ in parts]
    sizes[0] += n - sum(sizes)
    drawn = [part(rng, size) for (_, part), size in zip(parts, sizes, strict=True)]
    order = rng.permutation(n)
    return np.concatenate([a for a, _ in drawn])[order], np.concatenate([b for _, b in drawn])[
        order
    ]


def _sample_atan2(rng, n):
    return _pairs(
        rng,
        n,
        [
            (0.4, lambda r, k: (r.uniform(-10, 10, k), r.uniform(-10, 10, k))),
            (0.3, lambda r, k: (_random_bits(r, k), _random_bits(r, k))),
            (0.2, lambda r, k: (_log_uniform(r, k, -70, 70), r.uniform(-1, 1, k))),
            (0.1, lambda r, k: (r.uniform(-1, 1, k), _log_uniform(r, k, -70, 70))),
        ],
    )


def _sample_hypot(rng, n):
    def close(r, k):
        a = _log_uniform(r, k, -1074, 1023)
        return a, a * r.uniform(0.5, 2.0, k)

    return _pairs(
        rng,
        n,
        [
            (0.4, lambda r, k: (r.uniform(-10, 10, k), r.uniform(-10, 10, k))),
            (0.3, lambda r, k: (_random_bits(r, k), _random_bits(r, k))),
            (0.2, close),
            (0.1, lambda r, k: (r.uniform(-1, 1, k), _log_uniform(r, k, -80, 80))),
        ],
    )


_INF = math.inf
_NAN = math.nan
_TINY = 5e-324
_MAX = 1.7976931348623157e308
_SPECIALS = (0.0, -0.0, _INF, -_INF, _NAN, _TINY, -_TINY, 2.2250738585072014e-308, _MAX, -_MAX)
_HUGE_TRIG = (
    1e22,
    1e300,
    2.0**1023,
    6381956970095103.0 * 2.0**797,  # the double nearest a multiple of π/2 (Kahan, McDonald)
    5.0e-324,
    math.pi / 2,
    math.pi,
    3 * math.pi / 2,
    1647099.0,
    1647099.5,
    0.7853981633974483,
    0.7853981633974484,
    2.0**-26,
    2.0**-27,
)
_EXP_EDGES = (
    709.782712893384,
    709.7827128933841,
    -745.1332191019411,
    -745.1332191019412,
    -708.3964185322641,
    -708.4,
    -744.44,
    -38.816242111356935,
    -38.81624211135694,
    0.34657359027997264,
    1.0397207708399179,
    2.0**-54,
    2.0**-55,
    1e-300,
    1.0,
    -1.0,
)
_LOG_EDGES = (
    1.0,
    2.0,
    0.5,
    0.7071067811865476,
    0.7071067811865475,
    1.4142135623730951,
    1.0000000000000002,
    0.9999999999999999,
    -1.0,
    math.e,
)
_ACOS_EDGES = (
    1.0,
    -1.0,
    0.5,
    -0.5,
    0.49999999999999994,
    -0.49999999999999994,
    0.9999999999999999,
    -0.9999999999999999,
    1.0000000000000002,
    2.0,
    -2.0,
    1e-17,
)


def _singles(values) -> tuple[tuple[float], ...]:
    return tuple((float(v),) for v in values)


def _pair_edges() -> tuple[tuple[float, float], ...]:
    values = (0.0, -0.0, 1.0, -1.0, _INF, -_INF, _NAN, _TINY, -_TINY, _MAX, -_MAX, 1e-300, 3.0)
    return tuple((a, b) for a in values for b in values)


KERNELS: dict[str, Kernel] = {
    kernel.name: kernel
    for kernel in (
        Kernel("sin", 1, "sin", _sample_trig, _singles(_SPECIALS + _HUGE_TRIG), "sin"),
        Kernel("cos", 1, "cos", _sample_trig, _singles(_SPECIALS + _HUGE_TRIG), "cos"),
        Kernel(
            "atan",
            1,
            "atan",
            _sample_atan,
            _singles(_SPECIALS + (1.0, 0.4375, 2.4375, 2.0**66)),
            "arctan",
        ),
        Kernel("atan2", 2, "atan2", _sample_atan2, _pair_edges(), "arctan2"),
        Kernel("exp", 1, "exp", _sample_exp, _singles(_SPECIALS + _EXP_EDGES), "exp"),
        Kernel("expm1", 1, "expm1", _sample_expm1, _singles(_SPECIALS + _EXP_EDGES), "expm1"),
        Kernel("log", 1, "log", _sample_log, _singles(_SPECIALS + _LOG_EDGES), "log"),
        Kernel(
            "tanh",
            1,
            "tanh",
            _sample_tanh,
            _singles(_SPECIALS + (22.0, 1.0, 0.55, 2.0**-55)),
            "tanh",
        ),
        Kernel("hypot", 2, "hypot", _sample_hypot, _pair_edges(), "hypot"),
        Kernel("acos", 1, "acos", _sample_acos, _singles(_SPECIALS + _ACOS_EDGES), "arccos"),
    )
}


def inputs(kernel: Kernel, samples: int, seed: int) -> tuple[np.ndarray, ...]:
    """The edge cases, then ``samples`` random inputs of ``kernel``, as ``arity`` arrays."""
    rng = np.random.default_rng([seed, sorted(KERNELS).index(kernel.name)])
    drawn = kernel.sample(rng, samples)
    edges = np.array(kernel.edges, dtype=np.float64).reshape(-1, kernel.arity)
    return tuple(np.concatenate([edges[:, i], drawn[i]]) for i in range(kernel.arity))


def float_form_values(kernel: Kernel, args: tuple[np.ndarray, ...]) -> np.ndarray:
    """The float form on every input (a Python loop: what the per-vessel laws call)."""
    function = getattr(ieee_math, kernel.name)
    if kernel.arity == 1:
        return np.array([function(v) for v in args[0].tolist()], dtype=np.float64)
    return np.array(
        [function(a, b) for a, b in zip(args[0].tolist(), args[1].tolist(), strict=True)],
        dtype=np.float64,
    )


def same_bits(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Elementwise: the same bits, any NaN equal to any NaN."""
    nan_a, nan_b = np.isnan(a), np.isnan(b)
    return np.where(nan_a | nan_b, nan_a & nan_b, a.view(np.int64) == b.view(np.int64))


def _needs_mpmath(kernel: Kernel, args: tuple[np.ndarray, ...]) -> np.ndarray:
    """The inputs whose value mpmath gives (finite, non-zero, inside the real domain)."""
    finite = np.ones(args[0].shape, dtype=bool)
    for a in args:
        finite &= np.isfinite(a) & (a != 0.0)
    if kernel.name == "log":
        finite &= args[0] > 0.0
    if kernel.name == "acos":
        finite &= np.abs(args[0]) <= 1.0
    return finite


def ulp_errors(name: str, args: tuple[list[float], ...], got: list[float]) -> list[float]:
    """Errors of ``got`` in ulps of the exact value of ``name`` on ``args`` (mpmath).

    An overflowed result counts as ``2**1024`` (so ``inf`` for a value beyond the largest
    float is right when that value rounds to infinity).
    """
    mpmath = require_mpmath()
    mpmath.mp.prec = REFERENCE_BITS
    mpf = mpmath.mpf
    function = getattr(mpmath, name)
    two_1024 = mpmath.ldexp(1, 1024)
    overflows = two_1024 - mpmath.ldexp(1, 970)  # the largest float plus half its ulp
    errors = []
    for inputs_, value in zip(zip(*args, strict=True), got, strict=True):
        exact = function(*[mpf(v) for v in inputs_])
        if value != value:
            errors.append(math.inf)
            continue
        magnitude = abs(exact)
        if math.isinf(value):
            if magnitude >= overflows and (exact > 0) == (value > 0):
                errors.append(0.0)  # rounds to infinity
                continue
            value_mp = two_1024 if value > 0 else -two_1024
        else:
            value_mp = mpf(value)
        if magnitude == 0:
            errors.append(0.0 if value == 0.0 else math.inf)
            continue
        exponent = max(int(mpmath.frexp(magnitude)[1]) - 1, -1022)
        exponent = min(exponent, 1023)
        errors.append(float(abs(value_mp - exact) / mpmath.ldexp(1, exponent - 52)))
    return errors


@dataclass
class KernelAccuracy:
    """What the study found for one function.

    Attributes:
        name: The function.
        inputs: How many inputs (edge cases included).
        max_ulp: The largest error in ulps over the inputs mpmath could judge.
        worst: The input of the largest error.
        special_mismatches: Special inputs whose bits are not C99's.
        forms_agree: Whether the array form gave the float form's bits on every input (for
            ``sin`` and ``cos``, ``sincos`` and ``sincos_array`` too).
    """

    name: str
    inputs: int
    max_ulp: float
    worst: tuple[float, ...]
    special_mismatches: int
    forms_agree: bool


def _tasks(kernel: Kernel, args, values, judged) -> Iterator[tuple]:
    index = np.flatnonzero(judged)
    for start in range(0, index.size, CHUNK):
        part = index[start : start + CHUNK]
        yield (
            kernel.reference,
            tuple(a[part].tolist() for a in args),
            values[part].tolist(),
            part,
        )


def _run_task(task) -> tuple[np.ndarray, list[float]]:
    reference, args, got, part = task
    return part, ulp_errors(reference, args, got)


def study_kernel(
    kernel: Kernel,
    samples: int,
    seed: int,
    pool=None,
    progress: Callable[[int], None] | None = None,
) -> KernelAccuracy:
    """Measures one function (see the module's docstring).

    Args:
        kernel: The function.
        samples: Random inputs, besides the edge cases.
        seed: Seed of the inputs.
        pool: An executor for the mpmath evaluations (``None``: in this process).
        progress: Called with the number of inputs done so far.

    Returns:
        Its accuracy and whether its two forms agree.
    """
    args = inputs(kernel, samples, seed)
    values = float_form_values(kernel, args)
    with np.errstate(all="ignore"):
        array_values = getattr(ieee_math, kernel.name + "_array")(*args)
        expected_special = getattr(np, kernel.numpy_name)(*args)
    forms_agree = bool(same_bits(values, array_values).all())
    if kernel.name in ("sin", "cos"):  # sincos's two forms give the same bits too
        part = 0 if kernel.name == "sin" else 1
        pairs = [ieee_math.sincos(v) for v in args[0].tolist()]
        both = np.array([p[part] for p in pairs], dtype=np.float64)
        with np.errstate(all="ignore"):
            both_array = ieee_math.sincos_array(args[0])[part]
        forms_agree &= bool(same_bits(values, both).all() & same_bits(values, both_array).all())
    judged = _needs_mpmath(kernel, args)
    special_mismatches = int((~same_bits(values, expected_special) & ~judged).sum())
    errors = np.zeros(values.shape)
    tasks = _tasks(kernel, args, values, judged)
    results = map(_run_task, tasks) if pool is None else pool.map(_run_task, tasks)
    done = 0
    for part, part_errors in results:
        errors[part] = part_errors
        done += len(part)
        if progress is not None:
            progress(done)
    if progress is not None:
        progress(int(values.size))  # the inputs judged without mpmath, too
    worst = int(np.argmax(errors))
    return KernelAccuracy(
        kernel.name,
        int(values.size),
        float(errors[worst]),
        tuple(float(a[worst]) for a in args),
        special_mismatches,
        forms_agree,
    )


def run_study(
    names: list[str], samples: int, seed: int, workers: int | None, progress=None
) -> list[KernelAccuracy]:
    """:func:`study_kernel` of each named function, the mpmath work spread over ``workers``.

    Args:
        names: Functions of :data:`KERNELS`.
        samples: Random inputs per function.
        seed: Seed of the inputs.
        workers: Processes for mpmath (``None``: one per CPU; 1: this process).
        progress: Called as ``progress(done_inputs, note)`` over all functions.
    """
    require_mpmath()
    results = []
    offset = 0
    pool = None if workers == 1 else ProcessPoolExecutor(max_workers=workers)
    try:
        for name in names:
            kernel = KERNELS[name]
            report = (
                None if progress is None else (lambda done, o=offset, n=name: progress(o + done, n))
            )
            results.append(study_kernel(kernel, samples, seed, pool, report))
            offset += results[-1].inputs
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    return results


def accuracy_table(results: list[KernelAccuracy], samples: int, seed: int) -> str:
    """The study's Markdown table."""
    lines = [
        f"Kernel accuracy against mpmath ({REFERENCE_BITS}-bit reference), "
        f"{samples} random inputs per function plus edge cases, seed {seed}",
        "",
        "| function | inputs | max error (ulp) | worst input | special values C99 "
        "| float = array |",
        "|---|---:|---:|---|---|---|",
    ]
    for r in results:
        worst = ", ".join(repr(v) for v in r.worst)
        special = "yes" if r.special_mismatches == 0 else f"NO ({r.special_mismatches})"
        lines.append(
            f"| {r.name} | {r.inputs} | {r.max_ulp:.3f} | {worst} | {special} | "
            f"{'yes' if r.forms_agree else 'NO'} |"
        )
    return "\n".join(lines) + "\n"
