"""A communication link that carries one vessel's state to a follower, late."""

import math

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
    initial state (when in range), as the reference program does at ``k = 0``.

    Ports:
        sender_state (input, 5), receiver_state (input, 5).
        message (output, 6): ``[x, y, θ, vx, vy, delivered]``; it is discrete state, so the
            link has no direct feedthrough.

    Args:
        initial_sender_state: The sender's initial state (5 values).
        initial_receiver_state: The receiver's initial state (5 values).
        delay_steps: Delay in control periods (≥ 1).
        time_step: Control period (s).
        range: Largest sender–receiver distance that delivers (m); ``None`` is unlimited.
    """

    def __init__(
        self,
        initial_sender_state: np.ndarray,
        initial_receiver_state: np.ndarray,
        delay_steps: int,
        time_step: float,
        range: float | None = None,  # noqa: A002 (the scenario key's name)
    ):
        super().__init__()
        if delay_steps < 1:
            raise ValueError(f"delay_steps must be at least 1, got {delay_steps}")
        self._range = range
        message = self._message(
            np.asarray(initial_sender_state, dtype=float),
            np.asarray(initial_receiver_state, dtype=float),
        )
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

    def _message(self, sender: np.ndarray, receiver: np.ndarray | None) -> np.ndarray:
        """The message sent now: the sender's state and whether it reaches the receiver."""
        message = np.empty(MESSAGE_SIZE)
        message[:STATE_SIZE] = sender
        message[STATE_SIZE] = 1.0
        if self._range is not None:
            gap = math.hypot(sender[0] - receiver[0], sender[1] - receiver[1])
            message[STATE_SIZE] = 1.0 if gap <= self._range else 0.0
        return message

    def _update(self, context, discrete_state) -> None:
        sender = self.sender_port.Eval(context)
        receiver = None if self._range is None else self.receiver_port.Eval(context)
        new_message = self._message(sender, receiver)
        if not self._in_transit_size:
            discrete_state.get_mutable_vector(0).set_value(new_message)
            return
        queue = np.concatenate([context.get_discrete_state(1).get_value(), new_message])
        discrete_state.get_mutable_vector(0).SetFromVector(queue[:MESSAGE_SIZE])
        discrete_state.get_mutable_vector(1).SetFromVector(queue[MESSAGE_SIZE:])
