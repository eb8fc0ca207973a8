"""Collisions of large fleets are counted with k-d trees, to the dense count's number."""

import numpy as np

from usv_drake.analysis import measures


def wandering_fleet(seed):
    rng = np.random.default_rng(seed)
    start = rng.uniform(0.0, 6.0, size=(80, 2))
    positions = start + np.cumsum(rng.normal(scale=0.05, size=(60, 80, 2)), axis=0)
    obstacles = np.column_stack([rng.uniform(0.0, 6.0, size=(30, 2)), rng.uniform(0.1, 0.5, 30)])
    return positions, obstacles


def test_the_tree_count_equals_the_dense_count(monkeypatch):
    for seed in range(3):
        positions, obstacles = wandering_fleet(seed)
        fast = measures._collision_count_large(positions, obstacles, 0.25)
        alone = measures._collision_count_large(positions, np.zeros((0, 3)), 0.25)
        # The same fleet through the dense path, which it would not take by default.
        monkeypatch.setattr(measures, "ALL_PAIRS_MAX_VESSELS", 10**9)
        monkeypatch.setattr(measures, "LARGE_CLEARANCE_PAIRS", 10**12)
        dense = measures.collision_count(positions, obstacles, 0.25)
        assert fast == dense and dense > 100  # many contacts, starting and ending
        assert alone == measures.collision_count(positions, np.zeros((0, 3)), 0.25) > 50
        monkeypatch.undo()


def test_a_large_fleet_takes_the_tree_path_and_counts_one_touch(monkeypatch):
    calls = []
    tree_count = measures._collision_count_large

    def spy(*args):
        calls.append(args[0].shape)
        return tree_count(*args)

    monkeypatch.setattr(measures, "_collision_count_large", spy)
    positions = np.zeros((3, 1000, 2))
    positions[:, :, 0] = np.arange(1000) * 0.6  # 0.6 m apart: no contact at 0.25 m hulls
    positions[1, 1, 0] = 0.9  # vessels 2 and 3 touch at step 1 only
    assert measures.collision_count(positions, np.array([[-5.0, 0.0, 1.0]]), 0.25) == 1
    assert calls == [(3, 1000, 2)]
