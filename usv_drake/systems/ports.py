"""Reading a vector input port without the copy ``InputPort.Eval`` makes."""

import numpy as np
from pydrake.systems.framework import Context, InputPort


def input_view(port: InputPort, context: Context) -> np.ndarray:
    """The value of a vector input port as a read-only view, without copying it.

    ``port.Eval(context)`` returns a fresh NumPy copy, which costs about twice as much as
    this view of the value Drake already holds (about 1.1 µs against 0.55 µs, and every
    vessel reads several ports every step). The view is only valid while ``context`` is
    unchanged: read it within the calculation that asked for it, and copy what must be
    kept (a cached value, for instance).

    Args:
        port: A vector-valued input port of the system that owns ``context``.
        context: That system's context.

    Returns:
        The port's value, shape ``(port.size(),)``; writing to it raises.
    """
    return port.EvalBasicVector(context).value()
