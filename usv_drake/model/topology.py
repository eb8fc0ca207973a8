"""The communication graph of a fleet: its rules, degrees, Laplacian, leader and spanning tree.

``adjacency[i][j] = a_ij > 0`` means vessel ``i`` receives vessel ``j``'s state (an edge
``j → i``). Indices are 0-based here; messages name vessels by their names.
"""

import difflib
import numbers
from dataclasses import dataclass

import numpy as np

from usv_drake.errors import Problem


class TopologyError(ValueError):
    """The adjacency matrix cannot drive a formation (shape, signs, leader, reachability).

    Args:
        problems: Everything wrong, each keyed ``adjacency…`` or ``leader``.

    Attributes:
        problems: The same.
    """

    def __init__(self, problems: list[Problem]):
        self.problems = list(problems)
        super().__init__("; ".join(p.describe("") for p in self.problems))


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


def check_topology(
    adjacency: np.ndarray | list, names: list[str], leader: str | None = None
) -> tuple[Topology | None, list[Problem]]:
    """Every rule a communication graph must follow, checked once: its topology or its problems.

    The rules: ``A`` is ``N × N`` (one row and column per vessel) of finite weights ≥ 0
    with a zero diagonal; the leader is the named vessel or else the one vessel that
    listens to no one; and a chain of links reaches every vessel from the leader (a
    directed spanning tree rooted at it). Problems name where they are by the arguments'
    names, as a scenario's keys do: ``adjacency``, ``adjacency[i]`` (a row),
    ``adjacency[i][j]`` (an entry) or ``leader``.

    Args:
        adjacency: The matrix, a NumPy array or a list of rows.
        names: The ``N`` vessel names.
        leader: The leader's name; when ``None`` it is the one vessel with zero in-degree.

    Returns:
        ``(topology, [])`` when the graph can drive a formation (the topology's adjacency
        is a read-only array), else ``(None, problems)``.
    """
    matrix, problems = _as_matrix(adjacency, len(names))
    if matrix is None:
        return None, problems
    for i, j in np.argwhere(~np.isfinite(matrix) | (matrix < 0)):
        problems.append(
            Problem(f"adjacency[{i}][{j}]", f"must be a link weight ≥ 0, got {matrix[i, j]}")
        )
    for i in np.flatnonzero(np.diag(matrix) != 0):
        problems.append(
            Problem(
                f"adjacency[{i}][{i}]", f"{names[i]} cannot listen to itself; the diagonal is 0"
            )
        )
    if problems:
        return None, problems
    leader_index, problems = _leader_index(matrix, names, leader)
    if leader_index is None:
        return None, problems
    missing = unreachable(matrix, leader_index)
    if missing:
        listed = ", ".join(names[i] for i in missing)
        return None, [
            Problem(
                "adjacency",
                f"has no directed spanning tree rooted at the leader {names[leader_index]}: it "
                f"cannot reach {listed} (no chain of links carries the leader's state to them)",
            )
        ]
    matrix.setflags(write=False)  # the topology is shared and cached: nobody may edit it
    return Topology(adjacency=matrix, names=tuple(names), leader=leader_index), []


def make_topology(
    adjacency: np.ndarray | list, names: list[str], leader: str | None = None
) -> Topology:
    """Checks an adjacency matrix and returns its :class:`Topology` (see :func:`check_topology`).

    Args:
        adjacency: ``N × N`` matrix of non-negative weights with a zero diagonal.
        names: The ``N`` vessel names.
        leader: The leader's name; when ``None`` it is the one vessel with zero in-degree.

    Returns:
        The topology.

    Raises:
        TopologyError: With every problem, each naming where it is and the vessels involved.
    """
    topology, problems = check_topology(adjacency, names, leader)
    if topology is None:
        raise TopologyError(problems)
    return topology


def _as_matrix(adjacency: object, size: int) -> tuple[np.ndarray | None, list[Problem]]:
    """The adjacency as an ``N × N`` float array (one conversion), or why it is not one."""
    expected = f"must be {size}×{size} (one row and column per vessel)"
    if isinstance(adjacency, np.ndarray):
        rows = list(adjacency) if adjacency.ndim == 2 else None
        if rows is None or adjacency.shape != (size, size):
            shape = "×".join(str(n) for n in adjacency.shape) if adjacency.ndim else "a scalar"
            return None, [Problem("adjacency", f"{expected}, got {shape}")]
    elif isinstance(adjacency, list | tuple):
        rows = adjacency
    else:
        return None, [Problem("adjacency", f"{expected}, got {adjacency!r}")]
    if len(rows) == 0:
        return None, [
            Problem(
                "adjacency",
                f"is missing: give the {size}×{size} matrix of links "
                "(row i lists the vessels that vessel i listens to)",
            )
        ]
    problems = [
        Problem(f"adjacency[{i}]", f"must be a list of {size} link weights, got {row!r}")
        for i, row in enumerate(rows)
        if not isinstance(row, list | tuple | np.ndarray)
    ]
    if problems:
        return None, problems
    widths = {len(row) for row in rows}
    # A wrong row count, or every row equally wrong: one message about the shape.
    if len(rows) != size or (len(widths) == 1 and widths != {size}):
        shape = f"{len(rows)}×{widths.pop()}" if len(widths) == 1 else f"{len(rows)} rows"
        return None, [Problem("adjacency", f"{expected}, got {shape}")]
    problems = [
        Problem(f"adjacency[{i}]", f"has {len(row)} entries; it needs {size}, one per vessel")
        for i, row in enumerate(rows)
        if len(row) != size
    ]
    if problems:
        return None, problems
    try:
        return np.array(adjacency, dtype=float), []
    except (TypeError, ValueError):
        pass
    for i, row in enumerate(rows):
        for j, weight in enumerate(row):
            if isinstance(weight, bool) or not isinstance(weight, numbers.Real):
                problems.append(
                    Problem(f"adjacency[{i}][{j}]", f"must be a number, got {weight!r}")
                )
    return None, problems or [Problem("adjacency", "must hold numbers only")]


def _leader_index(
    matrix: np.ndarray, names: list[str], leader: str | None
) -> tuple[int | None, list[Problem]]:
    """The leader's index: the named vessel, or the one vessel that listens to no one."""
    if leader is not None:
        if leader not in names:
            close = difflib.get_close_matches(leader, names, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else f"; vessels: {', '.join(names)}"
            return None, [Problem("leader", f"{leader!r} is not a vessel{hint}")]
        return names.index(leader), []
    roots = [int(i) for i in np.flatnonzero(matrix.sum(axis=1) == 0)]
    if not roots:
        return None, [
            Problem(
                "adjacency",
                "every vessel listens to another, so none is the leader (the vessel with "
                "no incoming links): name the leader with the 'leader' key, or clear its row",
            )
        ]
    if len(roots) > 1:
        listed = ", ".join(names[i] for i in roots)
        return None, [
            Problem(
                "adjacency",
                f"{listed} listen to no one, but only the leader may: give each "
                "follower among them a link (a row with a non-zero entry)",
            )
        ]
    return roots[0], []
