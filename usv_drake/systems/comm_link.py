"""A communication link that carries one vessel's state to a follower, late."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from usv_drake.systems.plant import STATE_SIZE

#: A message is the sender's state followed by a delivered flag (1 delivered, 0 lost).
MESSAGE_SIZE = STATE_SIZE + 1


class CommLink(LeafSystem):
    """Delivers the sender's state ``delay_steps`` control periods late.

    Every period the link samples the sender's state; the sample is delivered
    ``delay_steps`` periods later. When the two vessels are farther apart than ``range`` at
    sampling time the message is lost: it arrives with its delivered flag at 0 and the
    follower ignores it. Before the first samples arrive the link delivers the sender's
    initial state, as the reference program does at ``k = 0``.

    Ports:
        sender_state (input, 5), receiver_state (input, 5).
        message (output, 6): ``[x, y, θ, vx, vy, delivered]``; it is discrete state, so the
            link has no direct feedthrough.

    Args:
        initial_message: The sender's initial state (5 values); delivered.
        delay_steps: Delay in control periods (≥ 1).
        time_step: Control period (s).
        range: Largest sender–receiver distance that delivers (m); ``None`` is unlimited.
    """

    def __init__(
        self,
        initial_message: np.ndarray,
        delay_steps: int,
        time_step: float,
        range: float | None = None,  # noqa: A002 (the scenario key's name)
    ):
        super().__init__()
        if delay_steps < 1:
            raise ValueError(f"delay_steps must be at least 1, got {delay_steps}")
        self._range = range
        message = np.append(np.asarray(initial_message, dtype=float), 1.0)
        # The queue holds the delay_steps messages in flight, oldest first; the oldest is the
        # output, so the output port is plain state.
        delivered_index = self.DeclareDiscreteState(BasicVector(message))
        self._in_transit_size = MESSAGE_SIZE * (delay_steps - 1)
        if self._in_transit_size:
            self.DeclareDiscreteState(BasicVector(np.tile(message, delay_steps - 1)))
        self.sender_port = self.DeclareVectorInputPort("sender_state", STATE_SIZE)
        self.receiver_port = self.DeclareVectorInputPort("receiver_state", STATE_SIZE)
        self.message_port = self.DeclareStateOutputPort("message", delivered_index)
        self.DeclarePeriodicDiscreteUpdateEvent(time_step, 0.0, self._update)

    def _update(self, context, discrete_state) -> None:
        sender = self.sender_port.Eval(context)
        delivered = 1.0
        if self._range is not None:
            gap = sender[:2] - self.receiver_port.Eval(context)[:2]
            delivered = 1.0 if float(np.hypot(gap[0], gap[1])) <= self._range else 0.0
        new_message = np.append(sender, delivered)
        if not self._in_transit_size:
            discrete_state.get_mutable_vector(0).SetFromVector(new_message)
            return
        queue = np.concatenate([context.get_discrete_state(1).get_value(), new_message])
        discrete_state.get_mutable_vector(0).SetFromVector(queue[:MESSAGE_SIZE])
        discrete_state.get_mutable_vector(1).SetFromVector(queue[MESSAGE_SIZE:])
