"""Prints the CPU time of a command and of every process it starts, orphans included.

The hostile suite's cost is mostly in children of a fork server and in the processes they
start, which ``time`` does not see once they are orphaned. Run as a child subreaper, this
reaps them all and sums their CPU::

    .venv/bin/python tests/hostile/cpu_time.py .venv/bin/python -m pytest -q -n 2 tests/hostile
"""

import ctypes
import os
import resource
import subprocess
import sys
import time

PR_SET_CHILD_SUBREAPER = 36


def main() -> int:
    """Runs ``sys.argv[1:]``, reaps every descendant, prints wall and CPU seconds."""
    ctypes.CDLL(None).prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0)
    start = time.monotonic()
    code = subprocess.call(sys.argv[1:])
    wall = time.monotonic() - start
    while True:  # orphans (the fork server, workers) are re-parented here when they end
        try:
            os.wait()
        except ChildProcessError:
            break
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    print(
        f"exit {code}; wall {wall:.1f} s; CPU {usage.ru_utime + usage.ru_stime:.1f} s "
        f"(user {usage.ru_utime:.1f} s, system {usage.ru_stime:.1f} s)",
        file=sys.stderr,
    )
    return code


if __name__ == "__main__":
    sys.exit(main())
