"""The speed baseline computes what the diagram does: docs/method.md §9, to the bit."""

import dataclasses

import numpy as np
import pytest

from usv_drake import simulate
from usv_drake.errors import InputError
from usv_drake.studies.numpy_loop import run_numpy_loop


def test_the_loop_reproduces_the_paper_reference_run_without_the_stop_rule(reference_scenario):
    loop = run_numpy_loop(reference_scenario, steps=1000, stop_at_goal=False)
    result = simulate(reference_scenario, steps=1000, stop_at_goal=False)
    assert loop.states.shape == result.states.shape == (1001, 6, 5)
    assert loop.escape_steps == result.escape_steps == [171, 196]
    np.testing.assert_array_equal(loop.states, result.states)


def test_the_loop_stops_where_the_diagram_stops(reference_scenario, reference_result):
    loop = run_numpy_loop(reference_scenario)
    assert loop.states.shape == reference_result.states.shape == (594, 6, 5)
    np.testing.assert_array_equal(loop.states, reference_result.states)


@pytest.mark.parametrize(
    ("change", "key"),
    [
        ({"avoidance": {"law": "improved"}}, "avoidance.law"),
        ({"escape": {"strategy": "tangent"}}, "escape.strategy"),
        ({"communication": {"delay_steps": 2}}, "communication.delay_steps"),
        ({"sensing": {"leader_sees_vessels": True}}, "sensing.leader_sees_vessels"),
    ],
)
def test_a_scenario_outside_section_2_is_refused_naming_the_key(reference_scenario, change, key):
    ((section, values),) = change.items()
    changed = dataclasses.replace(
        reference_scenario,
        **{section: dataclasses.replace(getattr(reference_scenario, section), **values)},
    )
    with pytest.raises(InputError, match=rf"paper_reference: {key}: .*docs/method\.md §9"):
        run_numpy_loop(changed, steps=1)
