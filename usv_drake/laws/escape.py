"""Escape from potential-field traps: the reference program's random kick, and the tangent rule.

The tangent rule is deterministic, so it also gets out of exactly symmetric traps (an
obstacle dead on the line to the goal, two obstacles balancing the attraction) where a
random kick only works by luck and the improved field alone still has an equilibrium:

1. *Enter* when the vessel is blocked far from its target: its velocity is at most
   ``stall_speed`` per axis (:func:`should_escape` applied to the velocity, not to the
   command: in a stiff field the command chatters while the vessel stays put) while the
   target is farther than ``min_length``, and the repulsion opposes the attraction.
   Remember the distance to the target at that moment and pick a side once
   (:func:`escape_side`).
2. *While escaping* (:func:`escape_command`), within range of a repulsion the
   attraction, which leads into the trap, is turned along the tangent of the repulsive
   field on that side, keeping its magnitude: the command is ``β F_rep + |a| τ``, so the
   vessel slides along the obstacles' level sets instead of sitting in their minimum.
   Out of range the command is the attraction plus a sidestep ``½ |a| τ`` perpendicular
   to it on the same side, so the vessel comes back diagonally, further along.
3. *Leave* (:func:`should_leave_escape`) when it is closer to the target than where it
   stalled and the attraction no longer points into the repulsion (the obstacle is no
   longer between the vessel and its target). Out of range it simply follows its plain
   command; back in range it slides on the same side, so it cannot fall back into the
   trap it left (the rule of the Bug family of planners).

For the leader the target is the goal; for a follower it is its formation slot
``p_L + δ_i``, and its attraction is its consensus velocity.
"""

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


#: Escape-state layout of a controller using the tangent rule: ``[active, side, entry]``.
ESCAPE_STATE_SIZE = 3


def escape_side(repulsive_force: np.ndarray, attraction: np.ndarray) -> float:
    """The side to slide on: ``+1`` counter-clockwise around the obstacle, ``-1`` clockwise.

    The side is the one toward which the attraction already leans (its component along
    the counter-clockwise tangent); an exact tie, as in a perfectly symmetric trap, goes
    counter-clockwise so the rule stays deterministic.

    Args:
        repulsive_force: The total repulsion on the vessel, shape ``(2,)``.
        attraction: The vessel's attraction (goal or consensus velocity), shape ``(2,)``.

    Returns:
        ``+1.0`` or ``-1.0``.
    """
    lean = repulsive_force[0] * attraction[1] - repulsive_force[1] * attraction[0]
    return -1.0 if lean < 0.0 else 1.0


def tangent_push(repulsive_force: np.ndarray, speed: float, side: float) -> np.ndarray:
    """A push of length ``speed`` along the repulsive field's tangent on ``side``.

    Args:
        repulsive_force: The total repulsion on the vessel, shape ``(2,)``.
        speed: Length of the push (m/s): the attraction's magnitude.
        side: ``+1`` counter-clockwise, ``-1`` clockwise (see :func:`escape_side`).

    Returns:
        The push, shape ``(2,)``; zero when there is no repulsion to slide along.
    """
    length = float(np.hypot(repulsive_force[0], repulsive_force[1]))
    if length == 0.0:
        return np.zeros(2)
    # (-y, x) is the counter-clockwise perpendicular of (x, y).
    scale = side * speed / length
    return np.array([-repulsive_force[1] * scale, repulsive_force[0] * scale])


def escape_command(
    attraction: np.ndarray,
    repulsive_force: np.ndarray,
    speed: float,
    side: float,
) -> np.ndarray:
    """The command of a vessel that is escaping (step 2 of the tangent rule).

    Args:
        attraction: Its attraction (goal or consensus velocity), shape ``(2,)``.
        repulsive_force: Its weighted repulsion, shape ``(2,)``.
        speed: Length of the tangential push (the attraction's magnitude, m/s).
        side: ``+1`` counter-clockwise, ``-1`` clockwise.

    Returns:
        ``β F_rep + speed · τ(F_rep)`` within range, ``a + ½ speed · τ(-a)`` out of it
        (the attraction itself, not a rate-limited copy of it, so the pull keeps its
        direction whatever the current velocity).
    """
    attraction = np.asarray(attraction, dtype=float)
    length = float(np.hypot(attraction[0], attraction[1]))
    # The pull is held to ``speed``: a follower's consensus velocity can exceed what it
    # can sail, and would then drag it straight back into the trap.
    pull = attraction * (speed / length) if length > speed else attraction
    if np.any(repulsive_force):
        return pull + repulsive_force + tangent_push(repulsive_force, speed, side)
    # Half the speed sideways: the sidestep must not beat the pull toward the target, or
    # the vessel would circle it instead of spiralling in.
    return pull + tangent_push(-attraction, 0.5 * speed, side)


def should_leave_escape(
    target_distance: float,
    entry_distance: float,
    attraction: np.ndarray,
    repulsive_force: np.ndarray,
) -> bool:
    """Whether a vessel sliding around an obstacle resumes its plain command.

    Args:
        target_distance: Distance to the target now (m).
        entry_distance: Distance to the target when the escape began (m).
        attraction: The vessel's attraction now, shape ``(2,)``.
        repulsive_force: The total repulsion now, shape ``(2,)``.

    Returns:
        True when the vessel is closer to its target than where it stalled and the
        attraction does not point into the repulsion (nothing repelling counts as clear).
    """
    # Out of range alone is not enough: the attraction would lead straight back into the
    # trap. The vessel keeps its side until it has made progress past the obstacle.
    clear_way = float(np.dot(attraction, repulsive_force)) >= 0.0
    return target_distance < entry_distance and clear_way


def next_escape_state(
    state: np.ndarray,
    velocity: np.ndarray,
    attraction: np.ndarray,
    repulsive_force: np.ndarray,
    target_distance: float,
    min_length: float,
    stall_speed: float,
) -> np.ndarray:
    """One period of the tangent rule's state machine.

    Args:
        state: ``[active, side, entry distance]`` now.
        velocity: The vessel's velocity now, shape ``(2,)``.
        attraction: Its attraction, shape ``(2,)``.
        repulsive_force: Its total repulsion (already weighted by ``β``), shape ``(2,)``.
        target_distance: Distance to its target (m).
        min_length: A stall is a trap only when the target is farther than this (m).
        stall_speed: Per-axis speed at or below which the vessel stalls (m/s).

    Returns:
        The state for the next period.
    """
    active = state[0] > 0.5
    if active:
        if should_leave_escape(target_distance, state[2], attraction, repulsive_force):
            return np.array([0.0, 0.0, 0.0])
        return np.array(state, dtype=float)
    opposed = float(np.dot(attraction, repulsive_force)) < 0.0
    if opposed and should_escape(velocity, target_distance, min_length, stall_speed):
        return np.array([1.0, escape_side(repulsive_force, attraction), target_distance])
    return np.array(state, dtype=float)
