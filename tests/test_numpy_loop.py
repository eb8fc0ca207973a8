"""The speed baseline computes what the diagram does: docs/method.md §9.

In the portable arithmetic to the bit; in NumPy's own, as a user writes it, to rounding.
"""

import dataclasses

import numpy as np
import pytest

from usv_drake import simulate
from usv_drake.errors import InputError
from usv_drake.studies.numpy_loop import NUMPY, PORTABLE, run_numpy_loop


def test_the_loop_reproduces_the_paper_reference_run_without_the_stop_rule(reference_scenario):
    loop = run_numpy_loop(reference_scenario, steps=1000, stop_at_goal=False, arithmetic=PORTABLE)
    result = simulate(reference_scenario, steps=1000, stop_at_goal=False)
    assert loop.states.shape == result.states.shape == (1001, 6, 5)
    assert loop.escape_steps == result.escape_steps == [171, 196]
    np.testing.assert_array_equal(loop.states, result.states)


def test_the_loop_stops_where_the_diagram_stops(reference_scenario, reference_result):
    loop = run_numpy_loop(reference_scenario, arithmetic=PORTABLE)
    assert loop.states.shape == reference_result.states.shape == (594, 6, 5)
    np.testing.assert_array_equal(loop.states, reference_result.states)


def test_the_timed_loop_in_numpys_arithmetic_is_the_same_program(
    reference_scenario, reference_result
):
    # NumPy's functions round their last bits as the CPU's kernels do; up to the leader's
    # first escape (step 171), where a stall test could tip, the runs agree to rounding.
    loop = run_numpy_loop(reference_scenario, steps=160, stop_at_goal=False, arithmetic=NUMPY)
    np.testing.assert_allclose(loop.states, reference_result.states[:161], rtol=0, atol=1e-9)
    assert loop.escape_steps == []
    moved = np.abs(loop.states[-1, :, :2] - loop.states[0, :, :2]).max()
    assert moved > 1.0  # the fleet has sailed: the agreement is not of states at rest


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
