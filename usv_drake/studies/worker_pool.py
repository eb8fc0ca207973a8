"""A pool of worker processes that stops with its command.

Benches that fan runs out to processes use this one pool: its workers load the plug-ins
their parent loaded (so the runs name the same laws), leave Ctrl-C to the parent, and are
terminated at once when the block ends, whether it ended by finishing, by an error or by a
signal. A worker still computing when the user asked the command to stop is never waited
for.
"""

import contextlib
import multiprocessing
import multiprocessing.pool
from collections.abc import Iterator

from usv_drake.plugins import load_plugins, loaded_plugins
from usv_drake.stopping import ignore_interrupts, quiet_start


@contextlib.contextmanager
def worker_pool(workers: int) -> Iterator[multiprocessing.pool.Pool]:
    """A process pool for the block; terminated, not drained, when the block ends.

    Args:
        workers: Worker processes.

    Yields:
        The pool (``imap`` keeps order and yields results as they come).
    """
    with quiet_start():
        pool = multiprocessing.Pool(workers, _start_worker, (loaded_plugins(),))
    try:
        yield pool
        pool.close()
    finally:
        pool.terminate()  # at once, also when stopped: no worker computes on
        pool.join()


def _start_worker(plugins: tuple[str, ...]) -> None:
    """A worker process: Ctrl-C is its parent's; the parent's plug-ins are loaded."""
    ignore_interrupts()
    load_plugins(plugins)
