"""Deadlocks broken by rule: no progress toward the slot for a while, then pass to starboard.

A follower is *deadlocked* when, for ``patience`` seconds, it has come no closer to its
slot ``p_L + δ_i`` than ``progress`` metres beyond the closest it had been, while farther
than ``tolerance`` from it: stopped (ORCA's zero velocity in front of a disc) or moving
(two followers locked in line, sailing away). The rule then breaks it the way the sea's
rule of the road has vessels meeting head on do: for ``passing`` seconds its command gets
a push to starboard, ``speed`` metres per second square to the right of the way to its
slot. Detection is deterministic (no draws), so the runs stay bit-identical.

The state per vessel is ``[closest, waiting, passing, found]``: the closest distance to
the slot since the last progress (m), the steps since then, the steps of passing left,
and 1 at the step a deadlock was found. All arithmetic is ``+ − × ÷``, √ and comparisons.
"""

from dataclasses import dataclass

import numpy as np

#: Entries of the state per vessel.
STATE_SIZE = 4


@dataclass(frozen=True)
class DeadlockRule:
    """The rule's parameters.

    Attributes:
        patience: Seconds without progress that make a deadlock.
        progress: Metres closer to the slot that count as progress.
        tolerance: Within this distance of its slot a vessel is never deadlocked (m).
        passing: Seconds of passing to starboard once a deadlock is found.
        speed: The starboard push (m/s).
        time_step: The control period (s).
    """

    patience: float
    progress: float
    tolerance: float
    passing: float
    speed: float
    time_step: float


def initial_state(distances: np.ndarray) -> np.ndarray:
    """The state before the first step, from each vessel's distance to its slot, ``(N, 4)``."""
    state = np.zeros((len(distances), STATE_SIZE))
    state[:, 0] = distances
    return state


def next_state(
    state: np.ndarray, distances: np.ndarray, rule: DeadlockRule, watched: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The state after one step, and which vessels a deadlock was found for.

    Args:
        state: ``(N, 4)``, as :func:`initial_state`.
        distances: Each vessel's distance to its slot now, ``(N,)``.
        rule: The rule.
        watched: Which vessels the rule watches (followers), ``(N,)`` bool.

    Returns:
        The new state, and the vessels found deadlocked at this step, ``(N,)`` bool.
    """
    closest, waiting, passing = state[:, 0], state[:, 1], state[:, 2]
    improved = distances < closest - rule.progress
    far = distances > rule.tolerance
    new = state.copy()
    new[:, 0] = np.where(improved | ~far, distances, closest)
    new[:, 1] = np.where(improved | ~far, 0.0, waiting + 1.0)
    new[:, 2] = np.maximum(passing - 1.0, 0.0)
    found = watched & far & (new[:, 1] * rule.time_step >= rule.patience) & (passing <= 0.0)
    steps = float(round(rule.passing / rule.time_step))
    new[found, 1] = 0.0
    new[found, 0] = distances[found]
    new[found, 2] = steps
    new[:, 3] = found
    return new, found


def starboard_push(state: np.ndarray, to_slot: np.ndarray, rule: DeadlockRule) -> np.ndarray:
    """The push each passing vessel adds to its command, ``(N, 2)`` (zero when not passing).

    Args:
        state: ``(N, 4)``.
        to_slot: Each vessel's vector to its slot, ``(N, 2)``.
        rule: The rule.
    """
    x, y = to_slot[:, 0], to_slot[:, 1]
    length = np.sqrt(x * x + y * y)
    safe = np.where(length > 0.0, length, 1.0)
    scale = np.where((state[:, 2] > 0.0) & (length > 0.0), rule.speed / safe, 0.0)
    # Starboard of the way (x, y) is (y, −x): the right-hand normal.
    return np.column_stack([scale * y, -scale * x])
