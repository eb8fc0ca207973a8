"""A communication link that carries one vessel's state to a follower, late.

Two implementations deliver the same messages: :class:`CommLink` (Python) models a range
limit; :class:`UnlimitedRangeLink` is a Drake C++ delay line for links whose range is
unlimited, and costs no Python call per step. :func:`make_comm_link` picks one.
"""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem
from pydrake.systems.primitives import AffineSystem

from usv_drake.model import ieee_math
from usv_drake.systems.plant import STATE_SIZE

#: A message is the sender's state followed by a delivered flag (1 delivered, 0 lost).
MESSAGE_SIZE = STATE_SIZE + 1

#: Longest delay (in steps) carried by the C++ delay line. Its matrices grow as the square
#: of the delay (a 600-step delay held 100 MB per link); up to this delay it costs less
#: per step than the Python link, beyond it about as much or more.
CPP_LINK_MAX_DELAY = 16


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
            gap = ieee_math.hypot(sender[0] - receiver[0], sender[1] - receiver[1])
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


class UnlimitedRangeLink(AffineSystem):
    """A link without range limit: the sender's state ``delay_steps`` periods late, in C++.

    Every message is delivered, so there is no receiver to measure a distance to. It is a
    Drake ``AffineSystem`` itself, one leaf system (a diagram around it would cost its own
    share of every step): its discrete state holds the ``delay_steps`` messages in flight,
    oldest first, and every period it shifts them by one and appends ``[sender state, 1]``;
    the output is the oldest. It is exact: each value is multiplied by 1 and summed with
    zeros, which changes nothing except that a negative zero becomes a positive one (see
    :func:`make_comm_link`). Before the first samples arrive it delivers the sender's
    initial state, as :class:`CommLink` does.

    Ports (an ``AffineSystem``'s names; :attr:`sender_port` and :attr:`message_port` are
    the handles, as :class:`CommLink`'s):
        u0 (input, 5): the sender's state.
        y0 (output, 6): the message ``[x, y, θ, vx, vy, delivered = 1]``; it depends on the
            state only, so the link has no direct feedthrough.

    Args:
        initial_sender_state: The sender's initial state (5 values).
        delay_steps: Delay in control periods (≥ 1).
        time_step: Control period (s).
    """

    def __init__(self, initial_sender_state: np.ndarray, delay_steps: int, time_step: float):
        if delay_steps < 1:
            raise ValueError(f"delay_steps must be at least 1, got {delay_steps}")
        size = MESSAGE_SIZE * delay_steps
        # x' = A x + B u + f0: blocks move one place toward the output, the new message
        # [u, 1] enters last; y = C x is the first (oldest) block.
        shift = np.eye(size, k=MESSAGE_SIZE)
        sample = np.zeros((size, STATE_SIZE))
        sample[size - MESSAGE_SIZE : size - 1, :] = np.eye(STATE_SIZE)
        flag = np.zeros(size)
        flag[size - 1] = 1.0
        super().__init__(
            A=shift,
            B=sample,
            f0=flag,
            C=np.eye(MESSAGE_SIZE, size),
            D=np.zeros((MESSAGE_SIZE, STATE_SIZE)),
            y0=np.zeros(MESSAGE_SIZE),
            time_period=time_step,
        )
        first = np.append(np.asarray(initial_sender_state, dtype=float), 1.0)
        self.configure_default_state(np.tile(first, delay_steps))
        self.sender_port = self.get_input_port()
        self.message_port = self.get_output_port()
        #: There is no receiver port: nothing depends on the distance.
        self.receiver_port = None


def make_comm_link(
    initial_sender_state: np.ndarray,
    initial_receiver_state: np.ndarray,
    delay_steps: int,
    time_step: float,
    range: float | None = None,  # noqa: A002 (the scenario key's name)
) -> CommLink | UnlimitedRangeLink:
    """The link from one vessel to another: C++ when it cannot lose messages, else Python.

    An unlimited range gets an :class:`UnlimitedRangeLink` (for delays up to
    :data:`CPP_LINK_MAX_DELAY`), unless the sender starts on a
    coordinate of negative zero (``-0.0``): the C++ delay line would deliver it as ``+0.0``,
    which could flip the sign of a zero velocity and so a heading downstream. Followers
    read only the positions of a message, and a position is ``-0.0`` only if it has been
    since the start (a sum is ``-0.0`` only when both terms are), so checking the initial
    state is enough for the fleet's results to be bit-identical to those with
    :class:`CommLink` (the message's velocity and heading may show ``+0.0`` for ``-0.0``).

    Args:
        initial_sender_state: The sender's initial state (5 values).
        initial_receiver_state: The receiver's initial state (5 values).
        delay_steps: Delay in control periods (≥ 1).
        time_step: Control period (s).
        range: Largest sender–receiver distance that delivers (m); ``None`` is unlimited.

    Returns:
        The link system (not yet added to a diagram).
    """
    sender = np.asarray(initial_sender_state, dtype=float)
    negative_zero = bool(np.any((sender[:2] == 0.0) & np.signbit(sender[:2])))
    if range is None and not negative_zero and delay_steps <= CPP_LINK_MAX_DELAY:
        return UnlimitedRangeLink(sender, delay_steps, time_step)
    return CommLink(sender, initial_receiver_state, delay_steps, time_step, range)
