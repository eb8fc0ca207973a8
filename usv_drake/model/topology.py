"""The communication graph of a fleet: degrees, Laplacian, leader and spanning tree.

``adjacency[i][j] = a_ij > 0`` means vessel ``i`` receives vessel ``j``'s state (an edge
``j → i``). Indices are 0-based here; messages name vessels by their names.
"""

from dataclasses import dataclass

import numpy as np


class TopologyError(ValueError):
    """The adjacency matrix cannot drive a formation (shape, signs, leader, reachability)."""


@dataclass(frozen=True)
class Topology:
    """A validated communication graph.

    Attributes:
        adjacency: ``A``, shape ``(N, N)``, non-negative, zero diagonal.
        names: Vessel names, in matrix order.
        leader: Index of the leader.
    """

    adjacency: np.ndarray
    names: tuple[str, ...]
    leader: int

    @property
    def size(self) -> int:
        """Number of vessels ``N``."""
        return len(self.names)

    @property
    def in_degrees(self) -> np.ndarray:
        """``d_i = Σ_j a_ij`` (row sums): how much each vessel listens."""
        return self.adjacency.sum(axis=1)

    @property
    def out_degrees(self) -> np.ndarray:
        """``d°_j = Σ_i a_ij`` (column sums): how much each vessel is listened to."""
        return self.adjacency.sum(axis=0)

    @property
    def degree_matrix(self) -> np.ndarray:
        """``D = diag(d_i)``."""
        return np.diag(self.in_degrees)

    @property
    def laplacian(self) -> np.ndarray:
        """``L = D - A``; its rows sum to zero."""
        return self.degree_matrix - self.adjacency

    def laplacian_eigenvalues(self) -> np.ndarray:
        """Eigenvalues of ``L``, sorted by real part then imaginary part."""
        values = np.linalg.eigvals(self.laplacian)
        return values[np.lexsort((values.imag, values.real))]

    def neighbours(self, index: int) -> list[int]:
        """Indices ``j`` with ``a_ij > 0``: whom vessel ``index`` listens to, in order."""
        return [int(j) for j in np.flatnonzero(self.adjacency[index] > 0)]

    def edges(self) -> list[tuple[int, int]]:
        """All edges as ``(sender j, receiver i)``, ordered by receiver then sender."""
        return [(j, i) for i in range(self.size) for j in self.neighbours(i)]

    def unreachable_from_leader(self) -> list[int]:
        """Vessels the leader's state can never reach along the edges."""
        return unreachable(self.adjacency, self.leader)


def unreachable(adjacency: np.ndarray, root: int) -> list[int]:
    """Indices that no directed path from ``root`` reaches.

    Args:
        adjacency: ``A`` with ``A[i][j] > 0`` for an edge ``j → i``.
        root: The start node.

    Returns:
        The unreachable indices, ascending.
    """
    reached = {root}
    frontier = [root]
    while frontier:
        sender = frontier.pop()
        for receiver in np.flatnonzero(adjacency[:, sender] > 0):
            if int(receiver) not in reached:
                reached.add(int(receiver))
                frontier.append(int(receiver))
    return [i for i in range(len(adjacency)) if i not in reached]


def make_topology(
    adjacency: np.ndarray | list, names: list[str], leader: str | None = None
) -> Topology:
    """Checks an adjacency matrix and returns its :class:`Topology`.

    Args:
        adjacency: ``N × N`` matrix of non-negative weights with a zero diagonal.
        names: The ``N`` vessel names.
        leader: The leader's name; when ``None`` it is the one vessel with zero in-degree.

    Returns:
        The topology.

    Raises:
        TopologyError: With a message that names the problem and the vessels involved.
    """
    try:
        matrix = np.array(adjacency, dtype=float)
    except (TypeError, ValueError) as error:
        raise TopologyError(f"is not a numeric matrix ({error})") from None
    size = len(names)
    if matrix.ndim != 2 or matrix.shape != (size, size):
        shape = "×".join(str(n) for n in matrix.shape) if matrix.ndim else "a scalar"
        raise TopologyError(f"must be {size}×{size} (one row and column per vessel), got {shape}")
    if not np.all(np.isfinite(matrix)):
        raise TopologyError("has entries that are not finite numbers")
    if np.any(matrix < 0):
        i, j = np.argwhere(matrix < 0)[0]
        raise TopologyError(f"has a negative weight at [{i}][{j}]; weights must be ≥ 0")
    if np.any(np.diag(matrix) != 0):
        i = int(np.flatnonzero(np.diag(matrix) != 0)[0])
        raise TopologyError(f"has a self-loop at [{i}][{i}] ({names[i]}); the diagonal must be 0")

    roots = [i for i in range(size) if matrix[i].sum() == 0]
    if leader is None:
        if len(roots) != 1:
            found = ", ".join(names[i] for i in roots) or "none"
            raise TopologyError(
                "must have exactly one vessel with zero in-degree (the leader) unless the "
                f"leader is named; vessels that receive from no one: {found}"
            )
        leader_index = roots[0]
    else:
        if leader not in names:
            raise TopologyError(f"names leader {leader!r}, which is not a vessel")
        leader_index = names.index(leader)

    missing = unreachable(matrix, leader_index)
    if missing:
        listed = ", ".join(names[i] for i in missing)
        raise TopologyError(
            f"has no directed spanning tree rooted at the leader {names[leader_index]}: "
            f"it cannot reach {listed}"
        )
    return Topology(adjacency=matrix, names=tuple(names), leader=leader_index)
