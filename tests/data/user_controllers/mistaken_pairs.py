"""Controller pairs with a user's mistakes in them, for tests of how they are reported.

- ``MISNAMED``: a follower whose command output is called ``velocity_cmd``;
- ``WRONG_SIZE``: a follower whose ``state`` input has 4 entries, not 5;
- ``NAN_FOLLOWER``: a follower whose command becomes NaN after half a second;
- ``NAN_LEADER``: a leader whose command becomes NaN after half a second, with the paper's
  fleet followers (so it runs vectorised too).
"""

import numpy as np
from pydrake.systems.framework import LeafSystem

from usv_drake import CONTROLLERS, ControllerPair


class Drifter(LeafSystem):
    """Sails east at 0.1 m/s, then (from ``nan_after`` seconds) commands NaN."""

    def __init__(
        self,
        command_port: str = "velocity_command",
        nan_after: float | None = None,
        state_size: int = 5,
    ):
        super().__init__()
        self._nan_after = nan_after
        self.DeclareVectorInputPort("state", state_size)
        self.DeclareVectorOutputPort(command_port, 2, self._command)

    def _command(self, context, output) -> None:
        late = self._nan_after is not None and context.get_time() >= self._nan_after
        output.set_value([np.nan, 0.0] if late else [0.1, 0.0])


PAPER = CONTROLLERS["paper"]

MISNAMED = ControllerPair(
    name="misnamed",
    leader=PAPER.leader,
    follower=lambda scenario, index, size: Drifter("velocity_cmd"),
)

WRONG_SIZE = ControllerPair(
    name="wrong_size",
    leader=PAPER.leader,
    follower=lambda scenario, index, size: Drifter(state_size=4),
)

NAN_FOLLOWER = ControllerPair(
    name="nan_follower",
    leader=PAPER.leader,
    follower=lambda scenario, index, size: Drifter(nan_after=0.5),
)

NAN_LEADER = ControllerPair(
    name="nan_leader",
    leader=lambda scenario, index, size: Drifter(nan_after=0.5),
    follower=PAPER.follower,
    fleet_followers=PAPER.fleet_followers,
)
