"""What validation derives from a scenario, frozen and kept beside it while it is unchanged.

A scenario is checked when it is loaded and again whenever it is built or run, because a
user may have changed it in Python since (``scenario.gains.goal = 0.3``). Checking a large
fleet is not free: its adjacency alone is N² numbers. So a valid scenario carries a frozen
:class:`ValidatedView`: its topology (the adjacency converted to a read-only array once),
keyed on a fingerprint of the scenario's whole content.

The scenario itself stays an ordinary editable dataclass: any change, however deep
(``scenario.adjacency[2][0] = 1.0``), changes the fingerprint, so a stale view is never
used and the next check validates afresh. Copies and pickles of a scenario leave the view
behind (see ``Scenario.__getstate__``).
"""

import dataclasses
import hashlib
import io
import pickle
from dataclasses import dataclass

from usv_drake.model.topology import Topology

#: The scenario attribute that holds its view (not a dataclass field: not compared,
#: printed, copied or pickled).
VIEW_ATTRIBUTE = "_validated_view"


@dataclass(frozen=True)
class ValidatedView:
    """What validation derived from a valid scenario.

    Attributes:
        fingerprint: The scenario's content when it was validated (:func:`fingerprint`).
        topology: Its communication graph; the adjacency is a read-only array.
    """

    fingerprint: bytes
    topology: Topology


def fingerprint(scenario: object) -> bytes | None:
    """A digest of everything a scenario holds, exact to the bit.

    Pickling walks nested dataclasses, lists and floats at C speed and writes every float's
    bits, so it tells ``0`` from ``0.0`` and ``-0.0``: equal digests mean the same content.
    For a 1000-vessel fleet it costs about what one conversion of the adjacency to an array
    does, a quarter of validating it. SHA-1 serves as a checksum here, not for security.
    Only the dataclass's fields are content: an attribute a user hung on the scenario (a
    note, a callback that does not pickle) is neither read when building nor digested.

    Args:
        scenario: The scenario.

    Returns:
        The digest, or ``None`` when a field holds something that does not pickle (the
        scenario is then validated every time).
    """
    content = scenario
    if dataclasses.is_dataclass(scenario):
        content = [getattr(scenario, field.name) for field in dataclasses.fields(scenario)]
    buffer = io.BytesIO()
    pickler = pickle.Pickler(buffer, protocol=pickle.HIGHEST_PROTOCOL)
    # Without the memo, equal content gives equal bytes whichever objects it shares: a
    # default "none" and one read from a file are the same string here, not a back-reference.
    pickler.fast = True
    try:
        pickler.dump(content)
    except (pickle.PicklingError, TypeError, AttributeError, RecursionError, ValueError):
        return None  # RecursionError, ValueError: a scenario that holds itself
    return hashlib.sha1(buffer.getbuffer(), usedforsecurity=False).digest()


def current_view(scenario: object, key: bytes | None = None) -> ValidatedView | None:
    """The scenario's view when its content has not changed since it was validated.

    Args:
        scenario: The scenario.
        key: Its :func:`fingerprint`, when already computed.

    Returns:
        The view, or ``None`` (never validated, changed since, or not fingerprintable).
    """
    view = scenario.__dict__.get(VIEW_ATTRIBUTE)
    if view is None:
        return None
    key = fingerprint(scenario) if key is None else key
    return view if key is not None and key == view.fingerprint else None


def remember(scenario: object, view: ValidatedView) -> None:
    """Keeps ``view`` beside the scenario it was derived from.

    Args:
        scenario: The scenario, just found valid.
        view: What validation derived, with the fingerprint taken before validating.
    """
    scenario.__dict__[VIEW_ATTRIBUTE] = view
