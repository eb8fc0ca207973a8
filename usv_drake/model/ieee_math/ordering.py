"""The larger and the smaller of two floats, as NumPy's ``maximum`` and ``minimum`` decide."""


def maximum(a: float, b: float) -> float:
    """``np.maximum(a, b)``: a NaN in either wins; on a tie (``-0.0`` and ``0.0``) ``b``."""
    return a if (a > b or a != a) else b


def minimum(a: float, b: float) -> float:
    """``np.minimum(a, b)``: a NaN in either wins; on a tie (``-0.0`` and ``0.0``) ``b``."""
    return a if (a < b or a != a) else b
