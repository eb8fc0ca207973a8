"""The portable kernels: float and array forms agree to the bit, C99's special values, ≤ 1 ulp.

The compiled kernels give the bits of their Python source as CPython runs it, on this CPU
and compiled for another.

The long measurement (10⁶ inputs per function) is ``usv-drake bench kernels``; these checks
are its cheap part.
"""

import ast
import builtins
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np
import pytest

from usv_drake.cli import main
from usv_drake.model import ieee_math
from usv_drake.model.ieee_math import compiled, pi_reduction
from usv_drake.studies import kernel_accuracy as study

ONE_ARGUMENT = ["sin", "cos", "atan", "exp", "expm1", "log", "tanh", "acos"]
TWO_ARGUMENTS = ["atan2", "hypot"]
INF, NAN = math.inf, math.nan


def _bits_equal(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(study.same_bits(np.asarray(a, float), np.asarray(b, float)).all())


@pytest.mark.parametrize("name", ONE_ARGUMENT + TWO_ARGUMENTS)
def test_the_float_and_array_forms_give_the_same_bits(name):
    kernel = study.KERNELS[name]
    samples = 40_000 if kernel.arity == 1 else 25_000
    args = study.inputs(kernel, samples, seed=7)
    values = study.float_form_values(kernel, args)
    arrays = getattr(ieee_math, name + "_array")(*args)
    mismatch = np.flatnonzero(~study.same_bits(values, arrays))
    assert mismatch.size == 0, [tuple(a[i] for a in args) for i in mismatch[:5]]


def test_array_forms_keep_the_shape_and_broadcast():
    x = np.linspace(-3.0, 3.0, 12).reshape(3, 4)
    assert ieee_math.sin_array(x).shape == (3, 4)
    assert _bits_equal(ieee_math.sin_array(x).ravel(), [ieee_math.sin(v) for v in x.ravel()])
    column = np.array([[1.0], [-2.0]])
    angles = ieee_math.atan2_array(column, x[0])
    assert angles.shape == (2, 4)
    expected = [[ieee_math.atan2(float(c), float(v)) for v in x[0]] for c in column[:, 0]]
    assert _bits_equal(angles, expected)
    v = np.array([[3.0, 4.0], [5.0, 12.0], [-8.0, 15.0]])
    assert ieee_math.norm_array(v).tolist() == [5.0, 13.0, 17.0]
    assert ieee_math.hypot_array(3.0, 4.0) == 5.0


# (function, arguments, expected): the values C99's Annex F fixes (signed zeros, infinities,
# NaN, thresholds), and a few exact results (hypot(3, 4) = 5).
EDGES = [
    ("sin", (0.0,), 0.0),
    ("sin", (-0.0,), -0.0),
    ("sin", (5e-324,), 5e-324),
    ("sin", (-5e-324,), -5e-324),
    ("sin", (INF,), NAN),
    ("sin", (-INF,), NAN),
    ("sin", (NAN,), NAN),
    ("cos", (0.0,), 1.0),
    ("cos", (-0.0,), 1.0),
    ("cos", (INF,), NAN),
    ("cos", (NAN,), NAN),
    ("atan", (-0.0,), -0.0),
    ("atan", (INF,), 1.5707963267948966),
    ("atan", (-INF,), -1.5707963267948966),
    ("atan2", (0.0, 0.0), 0.0),
    ("atan2", (-0.0, 0.0), -0.0),
    ("atan2", (0.0, -0.0), math.pi),
    ("atan2", (-0.0, -0.0), -math.pi),
    ("atan2", (0.0, 3.0), 0.0),
    ("atan2", (-0.0, 3.0), -0.0),
    ("atan2", (0.0, -3.0), math.pi),
    ("atan2", (-0.0, -3.0), -math.pi),
    ("atan2", (2.0, 0.0), math.pi / 2),
    ("atan2", (-2.0, -0.0), -math.pi / 2),
    ("atan2", (INF, INF), math.pi / 4),
    ("atan2", (-INF, INF), -math.pi / 4),
    ("atan2", (INF, -INF), 3 * math.pi / 4),
    ("atan2", (-INF, -INF), -3 * math.pi / 4),
    ("atan2", (1.0, INF), 0.0),
    ("atan2", (-1.0, INF), -0.0),
    ("atan2", (1.0, -INF), math.pi),
    ("atan2", (-1.0, -INF), -math.pi),
    ("atan2", (INF, 1.0), math.pi / 2),
    ("atan2", (-INF, -1.0), -math.pi / 2),
    ("atan2", (NAN, 1.0), NAN),
    ("atan2", (1.0, NAN), NAN),
    ("atan2", (1e-300, -1e300), math.pi),
    ("atan2", (-5e-324, 1.7976931348623157e308), -0.0),
    ("atan2", (1.0, 1.0), math.pi / 4),
    ("exp", (0.0,), 1.0),
    ("exp", (-0.0,), 1.0),
    ("exp", (INF,), INF),
    ("exp", (-INF,), 0.0),
    ("exp", (NAN,), NAN),
    ("exp", (709.8,), INF),
    ("exp", (-745.2,), 0.0),
    ("exp", (-745.0,), 5e-324),
    ("expm1", (0.0,), 0.0),
    ("expm1", (-0.0,), -0.0),
    ("expm1", (5e-324,), 5e-324),
    ("expm1", (INF,), INF),
    ("expm1", (-INF,), -1.0),
    ("expm1", (-40.0,), -1.0),
    ("expm1", (NAN,), NAN),
    ("expm1", (709.8,), INF),
    ("log", (1.0,), 0.0),
    ("log", (0.0,), -INF),
    ("log", (-0.0,), -INF),
    ("log", (-1.0,), NAN),
    ("log", (-INF,), NAN),
    ("log", (INF,), INF),
    ("log", (NAN,), NAN),
    ("log", (5e-324,), -744.4400719213812),
    ("log", (2.0,), 0.6931471805599453),
    ("tanh", (0.0,), 0.0),
    ("tanh", (-0.0,), -0.0),
    ("tanh", (-5e-324,), -5e-324),
    ("tanh", (INF,), 1.0),
    ("tanh", (-INF,), -1.0),
    ("tanh", (30.0,), 1.0),
    ("tanh", (NAN,), NAN),
    ("hypot", (3.0, 4.0), 5.0),
    ("hypot", (0.0, 0.0), 0.0),
    ("hypot", (-0.0, -0.0), 0.0),
    ("hypot", (-0.0, 2.5), 2.5),
    ("hypot", (INF, NAN), INF),
    ("hypot", (NAN, -INF), INF),
    ("hypot", (NAN, 1.0), NAN),
    ("hypot", (1.7976931348623157e308, 1.7976931348623157e308), INF),
    ("hypot", (1e308, 1e308), 1.4142135623730952e308),
    ("hypot", (3e-320, 4e-320), 5e-320),
    ("hypot", (5e-324, 5e-324), 5e-324),
    ("hypot", (1e300, 1e-300), 1e300),
    ("acos", (1.0,), 0.0),
    ("acos", (-1.0,), math.pi),
    ("acos", (0.0,), math.pi / 2),
    ("acos", (-0.0,), math.pi / 2),
    ("acos", (1.0000000000000002,), NAN),
    ("acos", (-INF,), NAN),
    ("acos", (NAN,), NAN),
    ("maximum", (NAN, 1.0), NAN),
    ("maximum", (-0.0, 0.0), 0.0),
    ("minimum", (0.0, -0.0), -0.0),
    ("minimum", (1.0, NAN), NAN),
]


@pytest.mark.parametrize(("name", "args", "expected"), EDGES)
def test_the_special_values_are_exact(name, args, expected):
    got = getattr(ieee_math, name)(*args)
    assert _bits_equal([got], [expected]), (got, expected)
    if name not in ("maximum", "minimum"):
        for copies in (1, 17):
            array = getattr(ieee_math, name + "_array")(*[np.full(copies, a) for a in args])
            assert _bits_equal(array, [expected] * copies), (copies, array, expected)


# Fused multiply-adds round a product and a sum once where the source rounds twice.
FUSED = re.compile(r"\b(v?f(n)?m(add|sub)\w*|fml[as]\w*)\b", re.IGNORECASE)


@pytest.mark.parametrize("name", ONE_ARGUMENT + TWO_ARGUMENTS + ["sincos"])
def test_the_compiled_float_forms_have_no_fused_multiply_add(name):
    kernel = compiled.FLOAT_FORMS[name]
    # Numba reads no machine code back from its cache: compile the same source, same options.
    fresh = numba.njit(kernel.signature, **{**compiled.OPTIONS, "cache": False})(kernel.source)
    assembly = fresh.inspect_asm(fresh.signatures[0])
    assert "ret" in assembly and "mulsd" in assembly  # the machine code is there to read
    assert not FUSED.search(assembly), FUSED.search(assembly).group(0)


def test_huge_arguments_reduce_exactly():
    # Correctly rounded values (mpmath at 3000 bits; sin(1e22) is the classic of the fdlibm
    # and CRlibm test sets); 6381956970095103·2**797 is the float nearest a multiple of π/2
    # (Kahan and McDonald), where a reduction with too few bits of π loses everything.
    nearest = 6381956970095103.0 * 2.0**797
    cases = {
        1e22: (-0.8522008497671888, 0.523214785395139),
        2.0**1023: (0.563127779850884, -0.826369834614148),
        1e300: (-0.8178819121159085, -0.5753861119575491),
        nearest: (1.0, -4.687165924254628e-19),
    }
    for x, (sine, cosine) in cases.items():
        assert (ieee_math.sin(x), ieee_math.cos(x)) == (sine, cosine), x
    x = np.array(list(cases))
    assert ieee_math.sin_array(x).tolist() == [s for s, _ in cases.values()]
    assert ieee_math.cos_array(-x).tolist() == [c for _, c in cases.values()]


def test_two_over_pi_is_correct_to_every_bit():
    mpmath = pytest.importorskip("mpmath", reason="the 2/π check needs mpmath (test extra)")
    mpmath.mp.prec = pi_reduction.TWO_OVER_PI_BITS + 64
    exact = int(mpmath.floor(mpmath.ldexp(2 / mpmath.pi, pi_reduction.TWO_OVER_PI_BITS)))
    assert pi_reduction.TWO_OVER_PI == exact
    assert pi_reduction.PIO2 == int(mpmath.floor(mpmath.ldexp(mpmath.pi / 2, 128)))


@pytest.mark.parametrize("name", ONE_ARGUMENT + TWO_ARGUMENTS)
def test_within_one_ulp_of_mpmath(name):
    pytest.importorskip("mpmath", reason="the accuracy check needs mpmath (pip install '.[test]')")
    kernel = study.KERNELS[name]
    result = study.study_kernel(kernel, samples=1500, seed=11)
    assert result.max_ulp <= 1.0, (result.max_ulp, result.worst)
    assert result.special_mismatches == 0
    assert result.forms_agree


# The IEEE operations the kernels may use; a call to anything of NumPy or math outside these
# would let the CPU or the C library choose the rounding again.
ALLOWED_NUMPY = {
    "abs", "asarray", "broadcast_arrays", "clip", "concatenate", "errstate", "flatnonzero",
    "float64", "frexp", "int64", "isfinite", "isinf", "nan", "ndarray", "select", "signbit",
    "sqrt", "where", "array", "ascontiguousarray", "subtract", "maximum", "minimum", "empty",
    "moveaxis", "ones_like", "zeros", "ufunc", "vectorize",
}  # fmt: skip
ALLOWED_MATH = {"copysign", "frexp", "inf", "isfinite", "nan", "sqrt"}


def test_the_kernels_call_no_transcendental_of_numpy_or_math():
    folder = Path(ieee_math.__file__).parent
    used = set()
    for path in folder.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name):
                if node.value.id in ("np", "math", "numpy"):
                    used.add((path.name, node.value.id, node.attr))
            if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Pow):
                used.add((path.name, "**", "pow"))  # C's pow() rounds as its library likes
            if isinstance(node, ast.ImportFrom) and node.module in ("math", "numpy"):
                used.update((path.name, node.module, a.name) for a in node.names)
    forbidden = {
        (file, module, name)
        for file, module, name in used
        if name not in (ALLOWED_MATH if module == "math" else ALLOWED_NUMPY)
    }
    assert not forbidden
    assert ("hypotenuse.py", "math", "sqrt") in used  # the walk does see the modules' calls


def test_a_missing_mpmath_is_one_line_saying_how_to_install_it(monkeypatch, capsys):
    real_import = builtins.__import__

    def no_mpmath(name, *args, **kwargs):
        if name == "mpmath":
            raise ImportError("no mpmath")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_mpmath)
    assert main(["bench", "kernels", "--samples", "10"]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.count("\n") == 1 and "pip install mpmath==1.4.1" in err


def test_the_bench_prints_the_table(capsys):
    pytest.importorskip("mpmath", reason="the bench needs mpmath (test extra)")
    assert (
        main(["bench", "kernels", "--samples", "200", "--functions", "log,atan2", "--workers", "1"])
        == 0
    )
    out = capsys.readouterr().out
    for name in ("log", "atan2"):
        assert f"| {name} | {200 + len(study.KERNELS[name].edges)} |" in out
    assert out.count("| yes | yes |") == 2


# The digest of every array form on inputs every NumPy draws alike (integer bit patterns and
# dyadic fractions); a fresh interpreter loads the kernels' files alone, without the package's
# __init__ (which loads Drake).
_STUB = """
import sys, types
for name, folder in (("usv_drake", "usv_drake"), ("usv_drake.model", "usv_drake/model")):
    module = types.ModuleType(name)
    module.__path__ = [sys.argv[1] + "/" + folder]
    sys.modules[name] = module
"""
_DIGEST = """
import hashlib
import numpy as np
from usv_drake.model import ieee_math
bits = np.arange(1, 8001, dtype=np.int64) * 0x1F3D5B79A2C4E6F % 0x7FF0000000000000
spread = np.where(bits % 3 == 0, -1.0, 1.0) * bits.view(np.float64)
typical = np.arange(-8000, 8000) / 512.0
x = np.concatenate([spread, typical, [0.0, -0.0, np.inf, -np.inf, np.nan]])
y = np.roll(x, 7)
digest = hashlib.sha256()
for name in ("sin", "cos", "atan", "exp", "expm1", "log", "tanh", "acos"):
    digest.update(getattr(ieee_math, name + "_array")(x).tobytes())
for name in ("atan2", "hypot"):
    digest.update(getattr(ieee_math, name + "_array")(y, x).tobytes())
result = digest.hexdigest()
"""


# Where the digest is recomputed: NumPy's dispatch without AVX-512, then without AVX2 too
# (numpy.show_config() lists the groups); the kernels compiled for the generic x86-64 (SSE2:
# no AVX, no FMA) instead of this CPU; and the kernels' Python source run by CPython.
ELSEWHERE = [
    {"NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR"},
    {"NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR X86_V3"},
    {"NUMBA_CPU_NAME": "generic"},
    {"NUMBA_DISABLE_JIT": "1"},
]


@pytest.mark.parametrize(
    "setting", ELSEWHERE, ids=lambda e: " ".join(f"{k}={v}" for k, v in e.items())
)
def test_the_array_forms_give_the_same_bits_compiled_for_any_cpu_and_interpreted(setting):
    here = {}
    exec(_DIGEST, here)
    root = str(Path(ieee_math.__file__).parents[3])
    run = subprocess.run(
        [sys.executable, "-c", _STUB + _DIGEST + "print(result)", root],
        env={**os.environ, **setting},
        capture_output=True,
        text=True,
        check=True,
    )
    assert run.stdout.strip() == here["result"], setting


def test_long_arrays_and_strided_views_give_each_elements_bits():
    rng = np.random.default_rng(5)
    x = np.concatenate([rng.uniform(-800.0, 800.0, 3 * 8192), [np.nan, -0.0, 1e300, 5e-324]])
    y = rng.uniform(-3.0, 3.0, x.size)
    for name in ("sin", "exp", "tanh", "log"):
        whole = getattr(ieee_math, name + "_array")(x)
        parts = np.concatenate(
            [getattr(ieee_math, name + "_array")(x[i : i + 1000]) for i in range(0, x.size, 1000)]
        )
        assert _bits_equal(whole, parts), name
        assert _bits_equal(getattr(ieee_math, name + "_array")(x[::3]), whole[::3]), name
    whole = ieee_math.atan2_array(y.reshape(4, -1), x.reshape(4, -1))
    assert whole.shape == (4, x.size // 4)
    pairs = zip(y.tolist(), x.tolist(), strict=True)
    assert _bits_equal(whole.ravel(), [ieee_math.atan2(b, a) for b, a in pairs])


def test_the_speed_bench_prints_both_tables(capsys, monkeypatch):
    from usv_drake.studies import kernel_speed

    monkeypatch.setattr(kernel_speed, "FLOAT_CALLS", 3)
    monkeypatch.setattr(kernel_speed, "FLOAT_ROUNDS", 1)
    monkeypatch.setattr(kernel_speed, "ARRAY_SIZES", ((10, 1e6, "µs", 1),))
    assert main(["bench", "kernels", "--speed"]) == 0
    out = capsys.readouterr().out
    assert "| hypot |" in out and "| ieee_math, 10 (µs) | NumPy, 10 (µs) |" in out
    for name in kernel_speed.FLOAT_CASES:
        assert out.count(f"| {name} |") == (1 if name == "maximum" else 2), name


def test_sincos_gives_the_bits_of_sin_and_cos_in_both_forms():
    (x,) = study.inputs(study.KERNELS["sin"], 30_000, seed=8)
    pairs = [ieee_math.sincos(v) for v in x.tolist()]
    sine, cosine = ieee_math.sincos_array(x)
    assert _bits_equal(sine, ieee_math.sin_array(x))
    assert _bits_equal(cosine, ieee_math.cos_array(x))
    assert _bits_equal([p[0] for p in pairs], [ieee_math.sin(v) for v in x.tolist()])
    assert _bits_equal([p[1] for p in pairs], [ieee_math.cos(v) for v in x.tolist()])
    assert _bits_equal(sine, [p[0] for p in pairs])
    long = np.tile(x[:9000], 3).reshape(3, -1)  # in blocks, and shaped
    sine, cosine = ieee_math.sincos_array(long)
    assert sine.shape == cosine.shape == (3, 9000)
    assert _bits_equal(cosine.ravel(), ieee_math.cos_array(long.ravel()))


def test_a_kernel_compiles_for_the_process_alone_where_numba_finds_no_cache_folder(monkeypatch):
    real = numba.njit

    def no_cache_folder(*args, **options):
        if options.get("cache"):
            raise RuntimeError("cannot cache function 'f': no locator available for file 'f.py'")
        return real(*args, **options)

    monkeypatch.setattr(numba, "njit", no_cache_folder)
    source = compiled.FLOAT_FORMS["hypot"].source
    kernel = compiled.jit(source, "float64(float64, float64)")
    assert kernel(3.0, 4.0) == 5.0
    assert kernel(1e300, 1e300) == source(1e300, 1e300)
    monkeypatch.setattr(numba, "njit", lambda *a, **o: (_ for _ in ()).throw(RuntimeError("x")))
    with pytest.raises(RuntimeError, match="x"):  # other errors are not swallowed
        compiled.jit(source)
