"""Products of small vectors and matrices, written out in a fixed order (no BLAS).

``@``, ``np.dot``, ``np.einsum`` and ``np.linalg`` hand their work to BLAS or LAPACK, whose
kernels are picked from the CPU at run time (FMA on one machine, not on another; other
blockings of the sums), so their last bits differ between machines. Everything that
reaches a simulated state multiplies through these functions instead: each sum is added
left to right, ``((a₀b₀ + a₁b₁) + a₂b₂) + …``, with no fused multiply-add, so the result is
the same on every CPU and for every leading shape.
"""

import numpy as np


def dot2(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """``x₁x₂ + y₁y₂`` of 2-vectors along the last axis (broadcast).

    Args:
        first: Vectors, shape ``(..., 2)``.
        second: Vectors, shape ``(..., 2)``.

    Returns:
        The dot products, shape ``(...)``.
    """
    return first[..., 0] * second[..., 0] + first[..., 1] * second[..., 1]


def rotate2(points: np.ndarray, cos_angle, sin_angle) -> np.ndarray:
    """Points turned counter-clockwise: ``(c x − s y, s x + c y)``.

    Args:
        points: Shape ``(..., 2)``.
        cos_angle: ``cos`` of the angle (scalar or broadcastable to ``(...)``).
        sin_angle: ``sin`` of the angle.

    Returns:
        The turned points, shape ``(..., 2)``.
    """
    x, y = points[..., 0], points[..., 1]
    return np.stack([cos_angle * x - sin_angle * y, sin_angle * x + cos_angle * y], axis=-1)


def matrix_product(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """``first @ second`` for small 2-D matrices, each entry summed left to right.

    Args:
        first: Shape ``(n, k)``.
        second: Shape ``(k, m)``.

    Returns:
        Shape ``(n, m)``.
    """
    first = np.asarray(first, dtype=float)
    second = np.asarray(second, dtype=float)
    rows, inner = first.shape
    if second.shape[0] != inner:
        raise ValueError(f"cannot multiply {first.shape} by {second.shape}")
    result = np.zeros((rows, second.shape[1]))
    for k in range(inner):
        result = result + first[:, k : k + 1] * second[k : k + 1, :]
    return result


def matrix_vector(matrix: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """``matrix @ vector`` for a small matrix, each entry summed left to right.

    Args:
        matrix: Shape ``(n, k)``.
        vector: Shape ``(k,)`` or ``(k, ...)`` (trailing axes broadcast).

    Returns:
        Shape ``(n,)`` or ``(n, ...)``.
    """
    matrix = np.asarray(matrix, dtype=float)
    vector = np.asarray(vector, dtype=float)
    total = np.zeros((matrix.shape[0],) + vector.shape[1:])
    for k in range(matrix.shape[1]):
        column = matrix[:, k].reshape((-1,) + (1,) * (vector.ndim - 1))
        total = total + column * vector[k]
    return total


def inverse3(matrix: np.ndarray) -> np.ndarray:
    """The inverse of a 3×3 matrix by its adjugate (cofactors over the determinant).

    Args:
        matrix: Shape ``(3, 3)``, invertible.

    Returns:
        Its inverse, shape ``(3, 3)``.

    Raises:
        ValueError: When the determinant is zero or not finite.
    """
    (a, b, c), (d, e, f), (g, h, i) = (tuple(float(v) for v in row) for row in matrix)
    cofactors = np.array(
        [
            [e * i - f * h, c * h - b * i, b * f - c * e],
            [f * g - d * i, a * i - c * g, c * d - a * f],
            [d * h - e * g, b * g - a * h, a * e - b * d],
        ]
    )
    determinant = a * cofactors[0, 0] + b * cofactors[1, 0] + c * cofactors[2, 0]
    if not (determinant != 0.0 and np.isfinite(determinant)):
        raise ValueError(f"the matrix is singular (determinant {determinant})")
    return cofactors / determinant
