"""The first-order consensus term that keeps a follower in its formation slot."""

import math
from collections.abc import Sequence

import numpy as np

from usv_drake.model import ieee_math


def edge_weight(error: np.ndarray) -> np.ndarray:
    """Weight of one consensus edge: ``2 - exp(-|e|²)``.

    It grows from 1 (slot error zero) to 2 (large error), so far-off neighbours pull harder.

    Args:
        error: Formation errors, shape ``(..., 2)``.

    Returns:
        The weights, shape ``(...)``.
    """
    ex, ey = error[..., 0], error[..., 1]
    return 2.0 - ieee_math.exp_array(-(ex * ex + ey * ey))


def saturate(vector: np.ndarray, max_length: float) -> np.ndarray:
    """Scales a vector down to at most ``max_length`` (zero stays zero).

    Args:
        vector: Vectors, shape ``(..., 2)``.
        max_length: Largest allowed length.

    Returns:
        ``min(|s|, max_length) * s / |s|``, same shape.
    """
    # Evaluated as docs/method.md §5 writes it, (min(|s|, d) · s) / |s| with |s| = √(x·x + y·y),
    # so that it rounds as the reference program does (a short vector comes back within an
    # ulp of itself, not necessarily equal); the zero vector stays zero.
    x, y = vector[..., 0:1], vector[..., 1:2]
    length = np.sqrt(x * x + y * y)
    safe = np.where(length == 0.0, 1.0, length)
    return np.minimum(length, max_length) * vector / safe


def consensus_term(
    position: np.ndarray,
    neighbour_positions: np.ndarray,
    relative_offsets: np.ndarray,
    weights: np.ndarray,
) -> np.ndarray:
    """Consensus term ``s_i = Σ_j a_ij w_ij e_ij`` (no normalisation).

    ``e_ij = (p_j - p_i) - (δ_j - δ_i)`` is the error of the slot relative to neighbour
    ``j``; it is zero when both vessels sit in their formation slots. Leading axes
    broadcast, so one call serves one follower or a whole fleet (pad missing neighbours
    with weight 0).

    Args:
        position: The follower's position ``p_i``, shape ``(..., 2)``.
        neighbour_positions: Positions ``p_j`` as received, shape ``(..., M, 2)``.
        relative_offsets: ``δ_j - δ_i`` for each neighbour, shape ``(..., M, 2)``.
        weights: Adjacency weights ``a_ij``, shape ``(..., M)``.

    Returns:
        The consensus term, shape ``(..., 2)``.
    """
    errors = slot_errors(position, neighbour_positions, relative_offsets)
    return weighted_sum(errors, weights, edge_weight(errors))


def slot_errors(
    position: np.ndarray, neighbour_positions: np.ndarray, relative_offsets: np.ndarray
) -> np.ndarray:
    """``e_ij = (p_j - p_i) - (δ_j - δ_i)`` per neighbour, shape ``(..., M, 2)``."""
    return (neighbour_positions - position[..., None, :]) - relative_offsets


def weighted_sum(errors: np.ndarray, weights: np.ndarray, edge_weights: np.ndarray) -> np.ndarray:
    """``Σ_j a_ij w_ij e_ij`` of :func:`slot_errors` and their :func:`edge_weight`.

    A caller that groups followers by their number of neighbours computes the edge weights
    of the whole fleet in one call (the exponential's cost is mostly per call) and sums
    each group's here: the same bits as :func:`consensus_term`.

    Args:
        errors: Slot errors, shape ``(..., M, 2)``.
        weights: Adjacency weights ``a_ij``, shape ``(..., M)``.
        edge_weights: ``w_ij``, shape ``(..., M)``.

    Returns:
        The consensus term, shape ``(..., 2)``.
    """
    terms = (weights * edge_weights)[..., None] * errors
    # Summed one neighbour at a time, in order, as docs/method.md §4's Σ and the reference
    # program do: a matrix product may fuse or reorder the additions and round otherwise.
    total = np.zeros(terms.shape[:-2] + (2,))
    for j in range(terms.shape[-2]):
        total = total + terms[..., j, :]
    return total


def consensus_xy(
    position: tuple[float, float],
    neighbours: Sequence[tuple[float, float]],
    relative_offsets: Sequence[tuple[float, float]],
    weights: Sequence[float],
) -> tuple[float, float]:
    """:func:`consensus_term` for one follower, in Python floats, bit-identical.

    The same operations in the same order (``ieee_math.exp`` gives the bits of
    ``ieee_math.exp_array``), and the sum starts from zero and adds one neighbour at a
    time (``0.0 + c₁ e₁ + c₂ e₂ …``), as the array form does. The per-vessel diagram calls
    this for every follower every step.

    Args:
        position: ``p_i``.
        neighbours: ``p_j`` as received, one pair per neighbour.
        relative_offsets: ``δ_j - δ_i`` for each neighbour.
        weights: ``a_ij`` for each neighbour.

    Returns:
        ``s_i`` as ``(x, y)``; zero without neighbours.
    """
    px, py = position
    total_x = total_y = 0.0
    # Without strict=: it costs a check per call, every step; the caller passes equal lengths.
    for (nx, ny), (ox, oy), weight in zip(neighbours, relative_offsets, weights):  # noqa: B905
        ex = (nx - px) - ox
        ey = (ny - py) - oy
        coefficient = weight * (2.0 - ieee_math.exp(-(ex * ex + ey * ey)))
        total_x = total_x + coefficient * ex
        total_y = total_y + coefficient * ey
    return total_x, total_y


def one_neighbour_term(
    position: tuple[float, float],
    neighbour: tuple[float, float],
    relative_offset: tuple[float, float],
    weight: float,
) -> tuple[float, float]:
    """:func:`consensus_xy` for one neighbour, without its loop (the common case).

    The same operations in the same order (the sum over one neighbour starts from zero:
    ``0.0 + c · e``), so the result is bit-identical to :func:`consensus_term`'s.

    Args:
        position: ``p_i``.
        neighbour: ``p_j`` as received.
        relative_offset: ``δ_j - δ_i``.
        weight: ``a_ij``.

    Returns:
        ``s_i`` as ``(x, y)``.
    """
    ex = (neighbour[0] - position[0]) - relative_offset[0]
    ey = (neighbour[1] - position[1]) - relative_offset[1]
    coefficient = weight * (2.0 - ieee_math.exp(-(ex * ex + ey * ey)))
    return 0.0 + coefficient * ex, 0.0 + coefficient * ey


def saturate_xy(x: float, y: float, max_length: float) -> tuple[float, float]:
    """:func:`saturate` for one vector in Python floats, bit-identical.

    Args:
        x: The vector's first component.
        y: Its second.
        max_length: Largest allowed length.

    Returns:
        The saturated vector as ``(x, y)``.
    """
    length = math.sqrt(x * x + y * y)  # correctly rounded, as np.sqrt
    safe = 1.0 if length == 0.0 else length
    # ieee_math.minimum(length, max_length), written out: this runs per follower per step.
    shortened = length if (length < max_length or length != length) else max_length
    return shortened * x / safe, shortened * y / safe
