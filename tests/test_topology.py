import numpy as np
import pytest

from usv_drake import TopologyError, make_topology

NAMES = [f"usv_{k}" for k in range(1, 7)]
FIGURE_2 = [
    [0, 0, 1, 0, 0, 0],
    [1, 0, 0, 0, 0, 1],
    [1, 1, 0, 0, 0, 0],
    [0, 1, 0, 0, 0, 0],
    [0, 0, 1, 0, 0, 0],
    [0, 0, 0, 1, 1, 0],
]
EQ_25 = [
    [0, 0, 0, 0, 0, 1],
    [0, 0, 0, 0, 0, 1],
    [1, 0, 0, 0, 0, 0],
    [0, 0, 0, 0, 0, 1],
    [0, 0, 0, 1, 0, 0],
    [0, 0, 0, 0, 0, 0],
]


def test_figure_2_degree_matrix_and_laplacian():
    # Figure 2 has no vessel with zero in-degree: name a leader to study its matrices.
    topology = make_topology(FIGURE_2, NAMES, leader="usv_1")
    np.testing.assert_array_equal(topology.degree_matrix, np.diag([1, 2, 2, 1, 1, 2]))
    expected_laplacian = [
        [1, 0, -1, 0, 0, 0],
        [-1, 2, 0, 0, 0, -1],
        [-1, -1, 2, 0, 0, 0],
        [0, -1, 0, 1, 0, 0],
        [0, 0, -1, 0, 1, 0],
        [0, 0, 0, -1, -1, 2],
    ]
    np.testing.assert_array_equal(topology.laplacian, expected_laplacian)
    np.testing.assert_array_equal(topology.laplacian.sum(axis=1), np.zeros(6))
    np.testing.assert_array_equal(topology.out_degrees, [2, 2, 2, 1, 1, 1])


def test_eq25_leader_spanning_tree_and_simple_zero_eigenvalue():
    topology = make_topology(EQ_25, NAMES)
    assert topology.leader == 5
    assert topology.unreachable_from_leader() == []
    assert topology.neighbours(2) == [0]
    assert topology.neighbours(4) == [3]
    assert topology.edges() == [(5, 0), (5, 1), (0, 2), (5, 3), (3, 4)]
    eigenvalues = topology.laplacian_eigenvalues()
    assert np.sum(np.abs(eigenvalues) < 1e-12) == 1  # rank L = N - 1
    np.testing.assert_allclose(sorted(eigenvalues.real), [0, 1, 1, 1, 1, 1], atol=1e-12)
    assert np.linalg.matrix_rank(topology.laplacian) == 5


def test_no_spanning_tree_names_unreachable_vessels():
    matrix = np.array(EQ_25)
    matrix[4] = [0, 0, 1, 0, 0, 0]  # usv_5 listens to usv_3 instead
    matrix[2] = [0, 0, 0, 0, 1, 0]  # and usv_3 to usv_5: a cycle the leader never reaches
    with pytest.raises(TopologyError, match=r"cannot reach usv_3, usv_5 \("):
        make_topology(matrix, NAMES)


def test_matrix_must_be_square_of_fleet_size():
    with pytest.raises(TopologyError, match=r"must be 6×6 .* got 6×5"):
        make_topology([row[:5] for row in EQ_25], NAMES)
    with pytest.raises(TopologyError, match=r"must be 6×6 .* got 5×6"):
        make_topology(EQ_25[:5], NAMES)


def test_two_roots_need_a_named_leader():
    matrix = np.array(EQ_25)
    matrix[0] = 0
    with pytest.raises(TopologyError, match="usv_1, usv_6 listen to no one"):
        make_topology(matrix, NAMES)


def test_named_leader_must_exist_and_negative_weights_refused():
    with pytest.raises(TopologyError, match="'boss'"):
        make_topology(EQ_25, NAMES, leader="boss")
    matrix = np.array(EQ_25, float)
    matrix[0, 5] = -1
    with pytest.raises(
        TopologyError, match=r"adjacency\[0\]\[5\]: must be a link weight ≥ 0, got -1.0"
    ):
        make_topology(matrix, NAMES)
