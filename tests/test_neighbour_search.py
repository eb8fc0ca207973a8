"""The fleet sensor's candidate list kept from step to step detects what a fresh search does."""

import numpy as np
import pytest

from usv_drake.model import neighbours
from usv_drake.model.neighbours import NeighbourSearch


def _fresh(search_args, positions):
    """The detections of a search that has never listed candidates before."""
    return NeighbourSearch(*search_args).detect(positions)


def _same(a, b):
    np.testing.assert_array_equal(a.counts, b.counts)
    np.testing.assert_array_equal(a.rows, b.rows)


@pytest.mark.parametrize("seed", range(4))
def test_a_kept_list_detects_what_a_fresh_search_does_over_a_random_walk(seed):
    rng = np.random.default_rng(seed)
    size = 60
    obstacles = np.column_stack([rng.uniform(0, 30, (40, 2)), rng.uniform(0.1, 0.8, 40)])
    sees = rng.random(size) < 0.7
    active = rng.random(size) < 0.9
    args = (obstacles, 1.5, sees, active)
    kept = NeighbourSearch(*args)
    positions = rng.uniform(0, 30, (size, 2))
    relisted = 0
    for step in range(300):
        # Mostly small moves (the list is kept), now and then a jump (it must be made again);
        # some steps put a pair exactly at the range, where the test is ``<=``.
        positions = positions + rng.normal(0.0, 0.03, positions.shape)
        if step % 37 == 0:
            positions[rng.integers(size)] += rng.normal(0.0, 3.0, 2)
        if step % 11 == 0:
            positions[1] = positions[0] + np.array([1.5, 0.0])
        listed = kept._listed_at
        _same(kept.detect(positions), _fresh(args, positions))
        relisted += kept._listed_at is not listed
    assert 5 < relisted < 200  # both the kept list and the relisting were exercised


def test_the_list_holds_until_a_vessel_has_moved_half_the_skin():
    search = NeighbourSearch(np.zeros((0, 3)), 1.0, np.ones(2, bool), np.ones(2, bool))
    start = np.array([[0.0, 0.0], [5.0, 0.0]])
    search.detect(start)
    listed = search._listed_at
    search.detect(start + [[0.3 * neighbours.SKIN, 0.0], [0.0, 0.0]])
    assert search._listed_at is listed
    search.detect(start + [[0.4 * neighbours.SKIN, 0.0], [0.0, 0.0]])
    assert search._listed_at is not listed
    # A pair that closes from beyond the range plus the skin to within the range in one
    # step: the move is larger than the skin allows, so the list is made again.
    far = np.array([[0.0, 0.0], [1.0 + 1.5 * neighbours.SKIN, 0.0]])
    search.detect(far)
    near = np.array([[0.0, 0.0], [0.9, 0.0]])
    assert search.detect(near).counts.tolist() == [1, 1]
