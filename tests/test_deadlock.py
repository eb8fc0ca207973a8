"""Deadlocks broken by rule: found after the patience, passed to starboard, counted."""

import numpy as np

from usv_drake import load_scenario, simulate
from usv_drake.model.deadlock import DeadlockRule, initial_state, next_state, starboard_push
from usv_drake.scenario.validation import validate
from usv_drake.scenario.variants import scenario_with_field

from .conftest import SCENARIOS

RULE = DeadlockRule(
    patience=1.0, progress=0.05, tolerance=0.5, passing=0.5, speed=0.25, time_step=0.1
)


def test_no_progress_for_the_patience_is_a_deadlock_and_starts_a_pass_to_starboard():
    watched = np.array([False, True, True])
    state = initial_state(np.array([0.0, 3.0, 3.0]))
    found_at = []
    for step in range(1, 13):
        # Vessel 1 stays 3 m from its slot; vessel 2 closes 0.1 m a step (progress).
        distances = np.array([0.0, 3.0, 3.0 - 0.1 * step])
        state, found = next_state(state, distances, RULE, watched)
        found_at += [(step, int(i)) for i in np.flatnonzero(found)]
        if step == 10:
            push = starboard_push(state, np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]]), RULE)
    assert found_at == [(10, 1)]
    # Heading east to its slot, starboard is south: the push is (0, −0.25); none for others.
    assert np.array_equal(push, [[0.0, 0.0], [0.0, -0.25], [0.0, 0.0]])
    # The pass lasts 5 steps: 3 are left two steps later.
    assert state[1, 2] == 3.0 and state[1, 3] == 0.0


def test_two_followers_locked_in_line_are_freed_and_the_deadlocks_counted():
    """``on_line`` 6: usv_5 pushes usv_4 ahead of it without the rule; with it they arrive."""
    paper = load_scenario(SCENARIOS / "paper.yaml")
    scenario = scenario_with_field(paper, 6, "on_line")
    scenario.avoidance.law, scenario.escape.strategy = "sensor_weighted", "tangent"
    scenario.deadlock.rule = "starboard"
    scenario.fleet_mode = "vectorized"
    result = simulate(scenario, until_fleet_arrives=True, progress=False)
    m = result.metrics
    assert m.fleet_arrived and m.collisions == 0
    events = m["filter_events"]["deadlock_starboard"]
    assert len(events) >= 1 and all(vessel != "usv_6" for _, vessel in events)


def test_the_rule_is_refused_with_a_formation_that_reshapes():
    paper = load_scenario(SCENARIOS / "paper.yaml")
    paper.deadlock.rule = "starboard"
    paper.guidance.planner = "chart"
    assert any("deadlock.rule" in str(p) for p in validate(paper))
    paper.guidance.reshape = "none"
    assert validate(paper) == []
