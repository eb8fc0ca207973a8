"""The same bytes on every machine: other CPU dispatch gives the committed trajectories.

NumPy picks its SIMD kernels from the CPU at import time, and OpenBLAS its own; a result
that leans on either is a result of the machine. Here every shipped scenario's first
``PREFIX_STEPS`` steps run in fresh processes with NumPy's dispatch switched down (no
AVX-512, then no AVX2 either) and with OpenBLAS told it runs on an older core, and each must
write the committed bytes; so must the portable kernels compiled for the architecture's
generic CPU instead of this one. The subprocess reports the dispatch it ran under, so a setting
that did not take effect fails the test instead of passing it vacuously.
"""

import hashlib
import json
import os
import subprocess
import sys

import pytest

from tests.golden import GOLDEN, HASHED, PREFIX_STEPS, ROOT, SCENARIOS

#: NumPy 2.5's dispatch groups above the x86-64-v2 baseline (``numpy.show_config()``).
AVX512 = ["X86_V4", "AVX512_ICL", "AVX512_SPR"]
AVX2_AND_ABOVE = ["X86_V3", *AVX512]

SETTINGS = {
    "no-avx512": {"NPY_DISABLE_CPU_FEATURES": " ".join(AVX512)},
    "no-avx2": {"NPY_DISABLE_CPU_FEATURES": " ".join(AVX2_AND_ABOVE)},
    "openblas-sandybridge": {
        "NPY_DISABLE_CPU_FEATURES": " ".join(AVX2_AND_ABOVE),
        "OPENBLAS_CORETYPE": "Sandybridge",
    },
    "openblas-haswell": {"OPENBLAS_CORETYPE": "Haswell"},
    # The kernels compiled for the generic CPU of this architecture (x86-64: SSE2, no AVX,
    # no FMA) instead of this one, and NumPy without AVX2: the machine of least features.
    "generic-cpu": {
        "NPY_DISABLE_CPU_FEATURES": " ".join(AVX2_AND_ABOVE),
        "NUMBA_CPU_NAME": "generic",
    },
}


def _committed(name: str) -> str:
    return (GOLDEN / f"{name}.prefix.sha256").read_text().strip()


@pytest.mark.slow
@pytest.mark.parametrize("setting", SETTINGS, ids=str)
def test_every_scenario_writes_the_committed_bytes_under_other_cpu_dispatch(setting):
    environment = {**os.environ, **SETTINGS[setting], "PYTHONHASHSEED": "0"}
    completed = subprocess.run(
        [sys.executable, "-m", "tests.portable_bits"],
        cwd=ROOT,
        env=environment,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert completed.returncode == 0, completed.stderr[-2000:]
    report = json.loads(completed.stdout.strip().splitlines()[-1])
    disabled = SETTINGS[setting].get("NPY_DISABLE_CPU_FEATURES", "").split()
    assert not set(disabled) & set(report["dispatch"]), report["dispatch"]
    assert report["openblas"] == SETTINGS[setting].get("OPENBLAS_CORETYPE")
    assert report["kernels_cpu"] == SETTINGS[setting].get("NUMBA_CPU_NAME", "host")
    differing = {
        name: digest for name, digest in report["digests"].items() if digest != _committed(name)
    }
    assert not differing, f"other bytes under {setting}: {sorted(differing)}"
    assert set(report["digests"]) == {path.stem for path in SCENARIOS}


@pytest.mark.parametrize(
    "path", [p for p in SCENARIOS if p.stem not in HASHED], ids=lambda p: p.stem
)
def test_the_prefix_digest_is_the_start_of_the_committed_trajectory(path):
    """The short runs' digests are the golden files' own first rows, not a second truth."""
    lines = (GOLDEN / f"{path.stem}.trajectory.csv").read_bytes().splitlines(keepends=True)
    prefix = b"".join(lines[: 2 + PREFIX_STEPS])  # the header, then steps 0 … PREFIX_STEPS
    assert hashlib.sha256(prefix).hexdigest() == _committed(path.stem)
