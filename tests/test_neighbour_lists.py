"""Large fleets' separations, clearances and collisions, from neighbour lists, equal the dense ones.

The neighbour lists (Verlet lists with a skin) serve many steps per k-d tree query; these
fleets are built so that lists expire often: vessels that stand still, crawl, sprint (a
step longer than the skin) and bunch up, among obstacles of mixed sizes.
"""

import numpy as np
import pytest

from usv_drake.analysis import measures


def mixed_fleet(seed: int, steps: int = 120, count: int = 90):
    """A fleet whose vessels move at very different speeds, and obstacles among them."""
    rng = np.random.default_rng(seed)
    start = rng.uniform(0.0, 8.0, size=(count, 2))
    speed = rng.choice([0.0, 0.01, 0.05, 0.3, 1.5], size=count)
    moves = rng.normal(size=(steps - 1, count, 2)) * speed[None, :, None]
    positions = np.concatenate([start[None], start + np.cumsum(moves, axis=0)])
    positions[steps // 2 :, :4] = positions[steps // 2, 0]  # four vessels meet and stay
    obstacles = np.column_stack([rng.uniform(0.0, 8.0, size=(50, 2)), rng.uniform(0.05, 0.8, 50)])
    return positions, obstacles


def dense(monkeypatch, function, *args):
    """``function`` through the all-pairs path, which these fleets would not take."""
    with monkeypatch.context() as patch:
        patch.setattr(measures, "ALL_PAIRS_MAX_VESSELS", 10**9)
        patch.setattr(measures, "LARGE_CLEARANCE_PAIRS", 10**12)
        return function(*args)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("skin", [0.05, 1.0, 4.0])
def test_neighbour_lists_give_the_dense_numbers(monkeypatch, seed, skin):
    positions, obstacles = mixed_fleet(seed)
    monkeypatch.setattr(measures, "SKIN", skin)
    separation = measures.min_separation(positions)
    clearance = measures.min_clearance(positions, obstacles)
    collisions = measures.collision_count(positions, obstacles, 0.2)
    assert separation.tobytes() == dense(monkeypatch, measures.min_separation, positions).tobytes()
    assert (
        clearance.tobytes()
        == dense(monkeypatch, measures.min_clearance, positions, obstacles).tobytes()
    )
    assert collisions == dense(monkeypatch, measures.collision_count, positions, obstacles, 0.2)
    assert separation[-1] == 0.0 and collisions > 20  # the meeting, and many contacts


def test_a_list_serves_many_steps_when_the_fleet_crawls():
    positions = np.zeros((200, 100, 2))
    positions[:, :, 0] = np.arange(100) * 3.0
    positions[:, :, 1] = np.linspace(0.0, 2.0, 200)[:, None]  # 1 cm a step, all together
    blocks = measures.neighbour_blocks(positions)  # SKIN / 2 = 0.5 m
    assert blocks[0] == (0, 50) and blocks[-1][1] == 200  # 49 steps of 1.005 cm within 0.5 m
    assert all(end == start for (_, end), (start, _) in zip(blocks, blocks[1:], strict=False))
