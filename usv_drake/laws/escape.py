"""Escape from potential-field traps: the reference program's random kick."""

import numpy as np


def should_escape(
    command: np.ndarray, attraction_length: float, min_length: float, stall_speed: float
) -> bool:
    """The reference program's trap test for the leader.

    The leader is taken to be trapped when the goal is still farther than ``min_length``
    (measured as the saturated distance ``min(ρ_g, d_max)``) yet every axis of its command
    is at most ``stall_speed``.

    Args:
        command: The leader's velocity command before limits, shape ``(2,)``.
        attraction_length: ``min(ρ_g, d_max)`` (m).
        min_length: Saturated distance above which a stall counts as a trap (1 m).
        stall_speed: Per-axis command magnitude at or below which the leader stalls (0.1 m/s).

    Returns:
        True when the escape must fire.
    """
    return bool(
        attraction_length > min_length
        and abs(command[0]) <= stall_speed
        and abs(command[1]) <= stall_speed
    )


def random_kick(draws: np.ndarray) -> np.ndarray:
    """The kick that replaces a trapped command: ``-1 + 2 r`` per axis.

    Args:
        draws: Two uniform draws in ``[0, 1)``.

    Returns:
        The replacement command, shape ``(2,)``, each axis in ``[-1, 1)``.
    """
    return -1.0 + 2.0 * np.asarray(draws, dtype=float)


def uniform_draws(seed: int, first: int, count: int) -> np.ndarray:
    """Draws ``first .. first+count-1`` of the seeded MT19937 stream of the reference program.

    The stream is ``numpy.random.RandomState(seed).random_sample()``; a draw is identified by
    its index so the generator's state is a single counter that lives in the Drake context.

    Args:
        seed: The generator's seed (the original program uses 5489).
        first: Index of the first draw wanted.
        count: Number of draws.

    Returns:
        The draws, shape ``(count,)``.
    """
    generator = np.random.RandomState(seed)
    return generator.random_sample(first + count)[first:]
