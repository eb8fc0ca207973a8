"""Prints, as JSON, the prefix digest of every shipped scenario and the CPU dispatch in force.

``tests/test_portable_bits.py`` runs this in subprocesses under other NumPy and OpenBLAS
dispatch settings and with the kernels compiled for another CPU (environment variables read
at import time, so they need a fresh process).
"""

import json
import os

import numba
import numpy as np
from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

from tests.golden import SCENARIOS, prefix_digest


def main() -> None:
    """Prints ``{"dispatch": [...], "openblas": ..., "kernels_cpu": ..., "digests": {...}}``."""
    np.seterr(all="ignore")  # a diverging rounding should show as other bytes, not warnings
    report = {
        "dispatch": [name for name in __cpu_dispatch__ if __cpu_features__.get(name)],
        "openblas": os.environ.get("OPENBLAS_CORETYPE"),
        "kernels_cpu": numba.config.CPU_NAME or "host",
        "digests": {path.stem: prefix_digest(path) for path in SCENARIOS},
    }
    print(json.dumps(report))


if __name__ == "__main__":
    main()
