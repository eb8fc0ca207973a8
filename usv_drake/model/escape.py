"""Escape from potential-field traps: the random kick, the tangent rule, the boundary rule.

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

The tangent rule does not get out of a cup (a concave arc across the route, mouth toward
the vessel): on the arc's sides the attraction points back along the wall as strongly as
the tangential push points out, so the two cancel; the vessel stalls, or leaves the
escape while still inside and falls back in. The *boundary rule*
(:func:`boundary_command`, :func:`next_boundary_state`) enters in the same way, but
slides along the wall at full speed whatever the attraction's part along it, and leaves
only once closer to its target than the closest point it reached beside the wall, by a
margin (the Bug planners' leave rule).

Every function works for one vessel (vectors of shape ``(2,)``, scalar distances, speeds
and sides) and for a whole fleet at once (vectors ``(N, 2)``, the rest ``(N,)``), with
the same numbers row by row: the per-vessel controllers call them for one vessel, the
vectorised fleet for all its followers. Each decision is taken per row (:func:`_pick`),
a dot product is ``x₁y₁ + x₂y₂`` written out (no BLAS, whose kernels differ between
CPUs) and a length is ``ieee_math``'s hypot, so the two modes give bit-identical results
on any machine. One vessel
is computed on NumPy scalars, which cost a tenth of 0-d arrays: this runs per vessel
per step in the per-vessel diagram.
"""

from typing import Protocol

import numpy as np

from usv_drake.model import ieee_math
from usv_drake.registry import Registry


def should_escape(
    command: np.ndarray,
    attraction_length: float | np.ndarray,
    min_length: float,
    stall_speed: float,
) -> bool | np.ndarray:
    """The reference program's trap test for the leader.

    The leader is taken to be trapped when the goal is still farther than ``min_length``
    (measured as the saturated distance ``min(ρ_g, d_max)``) yet every axis of its command
    is at most ``stall_speed``.

    Args:
        command: The leader's velocity command before limits, shape ``(2,)`` (or ``(N, 2)``
            for ``N`` vessels).
        attraction_length: ``min(ρ_g, d_max)`` (m), scalar (or shape ``(N,)``).
        min_length: Saturated distance above which a stall counts as a trap (1 m).
        stall_speed: Per-axis command magnitude at or below which the leader stalls (0.1 m/s).

    Returns:
        True when the escape must fire (for ``N`` vessels, a boolean array ``(N,)``).
    """
    x, y = _xy(command)
    return _both(attraction_length > min_length, (abs(x) <= stall_speed) & (abs(y) <= stall_speed))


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


def escape_side(repulsive_force: np.ndarray, attraction: np.ndarray) -> float | np.ndarray:
    """The side to slide on: ``+1`` counter-clockwise around the obstacle, ``-1`` clockwise.

    The side is the one toward which the attraction already leans (its component along
    the counter-clockwise tangent); an exact tie, as in a perfectly symmetric trap, goes
    counter-clockwise so the rule stays deterministic.

    Args:
        repulsive_force: The total repulsion on the vessel, shape ``(2,)`` (or ``(N, 2)``).
        attraction: The vessel's attraction (goal or consensus velocity), same shape.

    Returns:
        ``+1.0`` or ``-1.0`` (for ``N`` vessels, an array ``(N,)`` of them).
    """
    force_x, force_y = _xy(repulsive_force)
    pull_x, pull_y = _xy(attraction)
    lean = force_x * pull_y - force_y * pull_x
    return _pick(lean < 0.0, -1.0, 1.0)


def tangent_push(
    repulsive_force: np.ndarray, speed: float | np.ndarray, side: float | np.ndarray
) -> np.ndarray:
    """A push of length ``speed`` along the repulsive field's tangent on ``side``.

    Args:
        repulsive_force: The total repulsion on the vessel, shape ``(2,)`` (or ``(N, 2)``).
        speed: Length of the push (m/s): the attraction's magnitude; scalar or ``(N,)``.
        side: ``+1`` counter-clockwise, ``-1`` clockwise (see :func:`escape_side`); scalar
            or ``(N,)``.

    Returns:
        The push, shaped as ``repulsive_force``; exactly ``+0`` where there is no repulsion
        to slide along.
    """
    force_x, force_y = _xy(repulsive_force)
    length = _length(force_x, force_y)
    has_length = length != 0.0
    # A stand-in length of 1 where there is none keeps the division finite; those rows
    # become zeros below.
    scale = side * speed / _pick(has_length, length, 1.0)
    # (-y, x) is the counter-clockwise perpendicular of (x, y).
    push = _vectors(-force_y * scale, force_x * scale)
    return _pick_rows(has_length, push, np.zeros_like(push))


def escape_command(
    attraction: np.ndarray,
    repulsive_force: np.ndarray,
    speed: float | np.ndarray,
    side: float | np.ndarray,
) -> np.ndarray:
    """The command of a vessel that is escaping (step 2 of the tangent rule).

    Args:
        attraction: Its attraction (goal or consensus velocity), shape ``(2,)`` (or
            ``(N, 2)`` for ``N`` vessels).
        repulsive_force: Its weighted repulsion, same shape.
        speed: Length of the tangential push (the attraction's magnitude, m/s); scalar or
            ``(N,)``.
        side: ``+1`` counter-clockwise, ``-1`` clockwise; scalar or ``(N,)``.

    Returns:
        ``β F_rep + speed · τ(F_rep)`` within range, ``a + ½ speed · τ(-a)`` out of it
        (the attraction itself, not a rate-limited copy of it, so the pull keeps its
        direction whatever the current velocity); shaped as ``attraction``.
    """
    attraction = np.asarray(attraction, dtype=float)
    force = np.asarray(repulsive_force, dtype=float)
    pull = _held_pull(attraction, speed)
    force_x, force_y = _xy(force)
    repelled = (force_x != 0.0) | (force_y != 0.0)  # NaN counts, as in np.any
    if not isinstance(repelled, np.ndarray):  # one vessel: only the branch it takes
        if repelled:
            return pull + force + tangent_push(force, speed, side)
        return pull + tangent_push(-attraction, 0.5 * speed, side)
    within_range = pull + force + tangent_push(force, speed, side)
    # Half the speed sideways: the sidestep must not beat the pull toward the target, or
    # the vessel would circle it instead of spiralling in.
    out_of_range = pull + tangent_push(-attraction, 0.5 * speed, side)
    return _pick_rows(repelled, within_range, out_of_range)


def _held_pull(attraction: np.ndarray, speed) -> np.ndarray:
    """The attraction held to ``speed`` (its direction kept).

    A follower's consensus velocity can exceed what it can sail, and would then drag it
    straight back into the trap.
    """
    pull_x, pull_y = _xy(attraction)
    length = _length(pull_x, pull_y)
    held = length > speed
    ratio = speed / _pick(held, length, 1.0)  # unused where not held
    return _pick_rows(held, attraction * _column(ratio), attraction)


def should_leave_escape(
    target_distance: float | np.ndarray,
    entry_distance: float | np.ndarray,
    attraction: np.ndarray,
    repulsive_force: np.ndarray,
) -> bool | np.ndarray:
    """Whether a vessel sliding around an obstacle resumes its plain command.

    Args:
        target_distance: Distance to the target now (m); scalar or ``(N,)``.
        entry_distance: Distance to the target when the escape began (m); scalar or ``(N,)``.
        attraction: The vessel's attraction now, shape ``(2,)`` (or ``(N, 2)``).
        repulsive_force: The total repulsion now, same shape.

    Returns:
        True when the vessel is closer to its target than where it stalled and the
        attraction does not point into the repulsion (nothing repelling counts as clear);
        for ``N`` vessels, a boolean array ``(N,)``.
    """
    return _leaves(target_distance, entry_distance, _dot(attraction, repulsive_force))


def _leaves(target_distance, entry_distance, dot) -> bool | np.ndarray:
    """:func:`should_leave_escape` given the dot product of attraction and repulsion."""
    # Out of range alone is not enough: the attraction would lead straight back into the
    # trap. The vessel keeps its side until it has made progress past the obstacle.
    clear_way = dot >= 0.0
    return _both(target_distance < entry_distance, clear_way)  # `and` for one vessel


def next_escape_state(
    state: np.ndarray,
    velocity: np.ndarray,
    attraction: np.ndarray,
    repulsive_force: np.ndarray,
    target_distance: float | np.ndarray,
    min_length: float,
    stall_speed: float,
) -> np.ndarray:
    """One period of the tangent rule's state machine.

    Args:
        state: ``[active, side, entry distance]`` now, shape ``(3,)`` (or ``(N, 3)``, a row
            per vessel).
        velocity: The vessel's velocity now, shape ``(2,)`` (or ``(N, 2)``).
        attraction: Its attraction, same shape.
        repulsive_force: Its total repulsion (already weighted by ``β``), same shape.
        target_distance: Distance to its target (m); scalar or ``(N,)``.
        min_length: A stall is a trap only when the target is farther than this (m).
        stall_speed: Per-axis speed at or below which the vessel stalls (m/s).

    Returns:
        The state for the next period: a new array shaped as ``state``.
    """
    state = np.array(state, dtype=float)  # a copy: the result never aliases the input
    active, _, entry_distance = state.T
    dot = _dot(attraction, repulsive_force)
    leave = _both(active > 0.5, _leaves(target_distance, entry_distance, dot))
    # The flag is 0 or 1, so `<= 0.5` is `not active` (and cheaper than `~` on one flag).
    enter_if_trapped = (active <= 0.5) & (dot < 0.0)
    enter = _both(
        enter_if_trapped, should_escape(velocity, target_distance, min_length, stall_speed)
    )
    if not (_any(leave) or _any(enter)):
        return state  # the usual period: nothing changes
    side = escape_side(repulsive_force, attraction)
    entered = _vectors(np.ones_like(side), side, target_distance)
    state = _pick_rows(leave, np.zeros_like(state), state)
    return _pick_rows(enter, entered, state)


# --- The boundary rule: the tangent rule made to follow concave walls out. ---

#: How much closer to its target than the closest point it reached beside the obstacle a
#: vessel must come before the boundary rule lets it go (m): a hysteresis, so that the
#: wobble of sliding along a wall cannot count as progress.
BOUNDARY_LEAVE_MARGIN = 0.5

#: How much farther from its target than that closest point a vessel may be carried
#: before it gives the boundary up (m). A follower's target moves with the leader, and
#: followers sense each other: two of them sliding along each other would otherwise
#: sail off together, each taking the other for a wall.
BOUNDARY_GIVE_UP = 10.0

#: Out of range, the share of the held attraction kept in the command, and the length of
#: the sidestep, both as fractions of ``speed``. The sidestep is longer than the tangent
#: rule's half: on the side of a concave arc the attraction points back along the wall,
#: and a half sidestep only brought the vessel back to the wall where it left it. With a
#: pull of ¾ and a sidestep of 1 the vessel still spirals in toward its target (at 37°).
BOUNDARY_PULL, BOUNDARY_SIDESTEP = 0.75, 1.0


def boundary_command(
    attraction: np.ndarray,
    repulsive_force: np.ndarray,
    speed: float | np.ndarray,
    side: float | np.ndarray,
) -> np.ndarray:
    """The command of a vessel following an obstacle's boundary (the ``boundary`` rule).

    Within range, the attraction's part along the repulsion ``F`` is kept (it holds the
    vessel against the wall, where the repulsion balances it) and its part along the
    wall is replaced by a slide at ``speed`` on the chosen side. In the tangent rule that
    part stays, and on the sides of a concave arc it points back into the arc as strongly
    as the tangential push points out, so the two cancel and the vessel stalls in the
    arc. Out of range, the command is a share of the attraction and a sidestep on the
    same side (:data:`BOUNDARY_PULL`, :data:`BOUNDARY_SIDESTEP`).

    Args:
        attraction: Its attraction (goal or consensus velocity), shape ``(2,)`` (or
            ``(N, 2)`` for ``N`` vessels).
        repulsive_force: Its weighted repulsion, same shape.
        speed: Speed along the wall (m/s); scalar or ``(N,)``.
        side: ``+1`` counter-clockwise, ``-1`` clockwise; scalar or ``(N,)``.

    Returns:
        ``(1 + a'·F / |F|²) F + speed · τ(F)`` within range (``a'`` the attraction held
        to ``speed``), ``¾ a' + speed · τ(-a)`` out of it; shaped as ``attraction``.
    """
    attraction = np.asarray(attraction, dtype=float)
    force = np.asarray(repulsive_force, dtype=float)
    pull = _held_pull(attraction, speed)
    force_x, force_y = _xy(force)
    repelled = (force_x != 0.0) | (force_y != 0.0)  # NaN counts, as in np.any
    squared = force_x * force_x + force_y * force_y
    out_pull = BOUNDARY_PULL * pull
    if not isinstance(repelled, np.ndarray):  # one vessel: only the branch it takes
        if repelled:
            return force * (_dot(pull, force) / squared + 1.0) + tangent_push(force, speed, side)
        return out_pull + tangent_push(-attraction, BOUNDARY_SIDESTEP * speed, side)
    along = _dot(pull, force) / _pick(repelled, squared, 1.0)  # unused where not repelled
    within_range = force * _column(along + 1.0) + tangent_push(force, speed, side)
    out_of_range = out_pull + tangent_push(-attraction, BOUNDARY_SIDESTEP * speed, side)
    return _pick_rows(repelled, within_range, out_of_range)


def boundary_threshold(closest_distance, min_length: float):
    """The distance to its target below which a vessel may leave the boundary rule.

    Args:
        closest_distance: The closest it came to its target beside the obstacle (m);
            scalar or ``(N,)``.
        min_length: Within this of its target a stall is no trap (m), and it may always
            leave: a follower's closest distance can be near zero.

    Returns:
        ``max(closest - margin, min_length)``, shaped as ``closest_distance``.
    """
    return np.maximum(closest_distance - BOUNDARY_LEAVE_MARGIN, min_length)


def next_boundary_state(
    state: np.ndarray,
    velocity: np.ndarray,
    attraction: np.ndarray,
    repulsive_force: np.ndarray,
    target_distance: float | np.ndarray,
    min_length: float,
    stall_speed: float,
) -> np.ndarray:
    """One period of the boundary rule's state machine.

    It enters as the tangent rule does (:func:`next_escape_state`), remembering the
    distance to the target. While it follows, that entry becomes the closest the vessel
    has come to its target at a step within range of a repulsion: a point beside the
    wall (the Bug planners' closest point on the boundary). It leaves when its target is
    closer than :func:`boundary_threshold` of that distance (taken before this step's
    update) and the attraction does not point into the repulsion; inside a cup every
    point is farther from the target than the closest one beside the arc, so it leaves
    only once round the arc's end. It gives up when carried :data:`BOUNDARY_GIVE_UP`
    farther than that distance.

    Args:
        state: ``[active, side, closest distance]`` now, shape ``(3,)`` (or ``(N, 3)``).
        velocity: The vessel's velocity now, shape ``(2,)`` (or ``(N, 2)``).
        attraction: Its attraction, same shape.
        repulsive_force: Its total repulsion (already weighted by ``β``), same shape.
        target_distance: Distance to its target (m); scalar or ``(N,)``.
        min_length: A stall is a trap only when the target is farther than this (m).
        stall_speed: Per-axis speed at or below which the vessel stalls (m/s).

    Returns:
        The state for the next period: a new array shaped as ``state``.
    """
    state = np.array(state, dtype=float)  # a copy: the result never aliases the input
    active, side, closest = state.T
    following = active > 0.5
    dot = _dot(attraction, repulsive_force)
    past = _leaves(target_distance, boundary_threshold(closest, min_length), dot)
    carried_off = target_distance > closest + BOUNDARY_GIVE_UP
    leave = _both(following, past | carried_off)
    enter_if_trapped = (active <= 0.5) & (dot < 0.0)
    enter = _both(
        enter_if_trapped, should_escape(velocity, target_distance, min_length, stall_speed)
    )
    force_x, force_y = _xy(repulsive_force)
    beside = (force_x != 0.0) | (force_y != 0.0)
    closer = _both(_both(following, beside), target_distance < closest)
    if not (_any(leave) or _any(enter) or _any(closer)):
        return state  # the usual period: nothing changes
    state = _vectors(active, side, _pick(closer, target_distance, closest))
    state = _pick_rows(leave, np.zeros_like(state), state)
    if not _any(enter):
        return state
    new_side = escape_side(repulsive_force, attraction)
    entered = _vectors(np.ones_like(new_side), new_side, target_distance)
    return _pick_rows(enter, entered, state)


# --- The strategies a scenario chooses from (``escape.strategy``), as objects. ---


class EscapeStrategy(Protocol):
    """What a controller needs to know of an escape strategy to wire and run it.

    Attributes:
        name: The name scenarios use (``escape.strategy``).
        state_size: Entries of escape state each controller keeps (0: none). With state,
            every controller has an ``escape_state`` output, and the fleet logs them all.
        followers: Whether followers escape too (otherwise only the leader does).
        draws_per_kick: Uniform draws one escape takes from the seeded stream (0: the
            strategy is deterministic); the leader counts them in its ``draws_taken``.
    """

    name: str
    state_size: int
    followers: bool
    draws_per_kick: int


class NoEscape:
    """No escape: a trapped vessel stays trapped."""

    name = "none"
    state_size = 0
    followers = False
    draws_per_kick = 0


class RandomKick:
    """The reference program's escape, for the leader only.

    A stalled command (:func:`should_escape`) is replaced by a random one
    (:func:`random_kick`) drawn from the seeded stream (:func:`uniform_draws`).
    """

    name = "random_kick"
    state_size = 0
    followers = False
    draws_per_kick = 2

    def kick(
        self,
        command: np.ndarray,
        attraction_length: float,
        min_length: float,
        stall_speed: float,
        seed: int,
        taken: int,
    ) -> np.ndarray | None:
        """The command replacing a trapped one, or ``None`` when the leader is not trapped.

        Args:
            command: The leader's plain command, shape ``(2,)``.
            attraction_length: ``min(ρ_g, d_max)`` (m).
            min_length: Saturated distance above which a stall counts as a trap (m).
            stall_speed: Per-axis stall threshold (m/s).
            seed: Seed of the stream of draws.
            taken: Draws taken from it so far.

        Returns:
            The kick, shape ``(2,)``, or ``None``.
        """
        if not should_escape(command, attraction_length, min_length, stall_speed):
            return None
        return random_kick(uniform_draws(seed, taken, self.draws_per_kick))


class TangentEscape:
    """The deterministic tangent rule (see the module's description), for every vessel.

    Its state is :data:`ESCAPE_STATE_SIZE` entries ``[active, side, entry distance]``.
    """

    name = "tangent"
    state_size = ESCAPE_STATE_SIZE
    followers = True
    draws_per_kick = 0

    #: The command while escaping.
    command = staticmethod(escape_command)
    #: One period of the state machine.
    next_state = staticmethod(next_escape_state)


class BoundaryEscape:
    """The boundary rule (see the module's description), for every vessel.

    The tangent rule's entry, a slide along the wall that the attraction cannot cancel
    (:func:`boundary_command`), and a Bug-style leave (:func:`next_boundary_state`).

    Its state is :data:`ESCAPE_STATE_SIZE` entries ``[active, side, closest distance]``.
    """

    name = "boundary"
    state_size = ESCAPE_STATE_SIZE
    followers = True
    draws_per_kick = 0

    #: The command while following a boundary.
    command = staticmethod(boundary_command)
    #: One period of the state machine.
    next_state = staticmethod(next_boundary_state)


#: Every selectable escape strategy, by the name scenarios use (``escape.strategy``).
ESCAPES: Registry[EscapeStrategy] = Registry("escape strategy", group="usv_drake.escapes")
ESCAPES.register(NoEscape())
ESCAPES.register(RandomKick())
ESCAPES.register(TangentEscape())
ESCAPES.register(BoundaryEscape())


# --- One vessel or many: the helpers that let every function above take either. ---


def _xy(vectors: np.ndarray) -> tuple:
    """The x and y of a vector ``(2,)`` (NumPy scalars) or of each row of ``(N, 2)``."""
    components = np.asarray(vectors, dtype=float).T
    return components[0], components[1]


def _vectors(*components) -> np.ndarray:
    """Scalars into one vector ``(k,)``, or ``(N,)`` arrays into rows ``(N, k)``."""
    return np.array(np.broadcast_arrays(*components)).T


def _column(values) -> np.ndarray:
    """Per-vessel scalars as a column that scales each row of an ``(N, 2)`` array."""
    return np.asarray(values)[..., None]


def _pick(condition, if_true, if_false):
    """Per vessel, ``if_true`` where ``condition`` holds, else ``if_false`` (scalars, ``(N,)``)."""
    if isinstance(condition, np.ndarray):
        return np.where(condition, if_true, if_false)
    return if_true if condition else if_false


def _pick_rows(condition, if_true: np.ndarray, if_false: np.ndarray) -> np.ndarray:
    """Per vessel, the row of ``if_true`` where ``condition`` holds, else of ``if_false``."""
    if isinstance(condition, np.ndarray):
        return np.where(condition[:, None], if_true, if_false)
    return if_true if condition else if_false


def _dot(first: np.ndarray, second: np.ndarray):
    """Dot product of vectors (or of rows): ``x₁y₁ + x₂y₂``, in that order."""
    first = np.asarray(first, dtype=float)
    second = np.asarray(second, dtype=float)
    return first[..., 0] * second[..., 0] + first[..., 1] * second[..., 1]


def _length(x, y):
    """``hypot(x, y)`` per vessel: the array form on rows, the float form on one vessel."""
    if isinstance(x, np.ndarray):
        return ieee_math.hypot_array(x, y)
    return ieee_math.hypot(float(x), float(y))


def _both(first, second) -> bool | np.ndarray:
    """Per vessel, whether both hold: ``&`` on arrays, ``and`` on one vessel's flags.

    (``&`` between a NumPy and a Python boolean goes through a ufunc call, ten times the
    cost of ``and``.)
    """
    if isinstance(first, np.ndarray) or isinstance(second, np.ndarray):
        return first & second
    return bool(first and second)


def _any(flags) -> bool:
    """Whether ``flags`` holds for any vessel (``np.any`` costs 5 µs on one flag)."""
    return bool(flags.any()) if isinstance(flags, np.ndarray) else flags
