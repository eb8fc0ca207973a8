"""A progress bar on stderr for runs long enough to wonder about.

It stays silent when stderr is not a terminal (pipes, CI logs, tests) and during the first
seconds of a run, so short runs print nothing at all.
"""

import sys
import time
from typing import TextIO

#: A bar appears only once a run has taken this long (s).
DEFAULT_DELAY = 2.0

#: The bar is redrawn at most this often (s).
REDRAW_PERIOD = 0.1


class ProgressBar:
    """``[#####.....]  412/1000 steps  2.3 s`` redrawn in place on a terminal.

    Args:
        total: The number of steps a full run takes.
        stream: Where to draw (default ``sys.stderr``).
        enabled: ``None`` draws only when ``stream`` is a terminal; ``True`` or ``False``
            force it.
        delay: Seconds before the bar first appears.
        label: Word after the counts.
        clock: Returns seconds (injectable for tests).
    """

    def __init__(
        self,
        total: int,
        stream: TextIO | None = None,
        enabled: bool | None = None,
        delay: float = DEFAULT_DELAY,
        label: str = "steps",
        clock=time.monotonic,
    ):
        self.total = max(int(total), 1)
        self.stream = sys.stderr if stream is None else stream
        if enabled is None:
            isatty = getattr(self.stream, "isatty", None)
            enabled = bool(isatty and isatty())
        self.enabled = enabled
        self.delay = delay
        self.label = label
        self._clock = clock
        self._start = clock()
        self._last_draw = -float("inf")
        self._drawn = False

    def update(self, done: int, note: str = "") -> None:
        """Reports that ``done`` steps are finished (redraws when due).

        Args:
            done: Steps (or runs) finished.
            note: Text shown after the counts, e.g. ``1 failed``.
        """
        if not self.enabled:
            return
        now = self._clock()
        elapsed = now - self._start
        final = done >= self.total
        if elapsed < self.delay or (now - self._last_draw < REDRAW_PERIOD and not final):
            return
        self._last_draw = now
        self._drawn = True
        line = render_bar(done, self.total, elapsed, self.label, note=note)
        self.stream.write("\r" + line)
        self.stream.flush()

    def close(self) -> None:
        """Ends the bar's line, if one was drawn."""
        if self._drawn:
            self.stream.write("\n")
            self.stream.flush()
            self._drawn = False


def render_bar(
    done: int,
    total: int,
    elapsed: float,
    label: str = "steps",
    width: int = 30,
    note: str = "",
) -> str:
    """One line of progress.

    Args:
        done: Steps finished.
        total: Steps in all.
        elapsed: Seconds so far.
        label: Word after the counts.
        width: Characters inside the brackets.
        note: Extra text after the counts (e.g. ``1 failed``).

    Returns:
        The line, without a newline.
    """
    done = min(max(done, 0), total)
    filled = round(width * done / total)
    extra = f", {note}" if note else ""
    return (
        f"[{'#' * filled}{'.' * (width - filled)}] {done:>{len(str(total))}}/{total} {label}"
        f"{extra}  {elapsed:.1f} s"
    )
