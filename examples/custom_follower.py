"""A follower controller of your own, plugged into the fleet without touching usv_drake.

The paper's followers agree on their slots with their neighbours over delayed links and
push away from obstacles. This one does neither: it steers straight for its slot beside
the leader, ``u = v_L + k (p_L + δ_i - p_i)``, reading the leader's state directly. The
leader keeps the paper's law (``CONTROLLERS["paper"].leader``).

The scenario ``custom_follower.yaml`` names the pair by import path
(``controller: custom_follower:SLOT_TRACKING``) of this file, loaded as a plug-in::

    usv-drake run examples/custom_follower.yaml --plugin examples/custom_follower.py
    python examples/custom_follower.py

Ports follow the conventions of ``usv_drake.scenario.controller``: inputs ``state`` and
``leader_state`` (``[x, y, θ, vx, vy]``), output ``velocity_command`` (``[vx, vy]``).
"""

from pathlib import Path

import numpy as np
from pydrake.systems.framework import LeafSystem

from usv_drake import (
    CONTROLLERS,
    ControllerPair,
    load_plugin,
    load_scenario,
    register_controllers,
    simulate,
)

#: How fast a slot error closes (1/s).
GAIN = 0.5


def slot_command(state: np.ndarray, leader_state: np.ndarray, offset: np.ndarray) -> np.ndarray:
    """The leader's velocity plus ``GAIN`` times the way to the slot ``p_L + δ``."""
    return leader_state[3:5] + GAIN * (leader_state[:2] + offset - state[:2])


class SlotTracker(LeafSystem):
    """A follower that tracks its formation slot beside the leader."""

    def __init__(self, offset: np.ndarray):
        super().__init__()
        self._offset = np.asarray(offset, dtype=float)
        self._state = self.DeclareVectorInputPort("state", 5)
        self._leader_state = self.DeclareVectorInputPort("leader_state", 5)
        self.DeclareVectorOutputPort("velocity_command", 2, self._command)

    def _command(self, context, output) -> None:
        state = self._state.Eval(context)
        leader_state = self._leader_state.Eval(context)
        output.set_value(slot_command(state, leader_state, self._offset))


def make_follower(scenario, index: int, sensor_size: int) -> SlotTracker:
    """The controller of follower ``index`` (it does not read its sensor)."""
    return SlotTracker(scenario.offsets[index])


#: The paper's leader with slot-tracking followers.
SLOT_TRACKING = ControllerPair(
    name="slot_tracking", leader=CONTROLLERS["paper"].leader, follower=make_follower
)


if __name__ == "__main__":
    load_plugin(__file__)  # the scenario's import path names this file's module
    register_controllers(SLOT_TRACKING)  # now `controller: slot_tracking` works as well
    result = simulate(load_scenario(Path(__file__).with_name("custom_follower.yaml")))
    for name, error in result.metrics["final_formation_error"].items():
        print(f"{name}: {error:.3f} m from its slot at the end")
