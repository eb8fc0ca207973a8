"""Which runs of a study share a batch, and how many to a batch.

A batch (:func:`usv_drake.simulation.simulate_batch`) steps all its members at once for as
long as its slowest member runs, and logs every member on every one of those steps. So
runs are grouped by what they must share (:func:`usv_drake.wiring.batched.batch_key`), and
a batch is bounded both in members and in the vessel-steps its logs hold.
"""

from collections.abc import Hashable, Sequence

#: Members per batch at most: large enough that a step's fixed cost is shared, small
#: enough that two workers get several batches each and a batch's logs stay small.
BATCH_SIZE = 100

#: Vessel-steps a batch logs at most (members × vessels × the longest member's steps + 1):
#: with the escape state logged too, about 0.6 GiB. A run above it alone runs alone.
MAX_BATCH_SAMPLES = 10_000_000


def batch_size(runs: int, workers: int) -> int:
    """Members per batch for ``runs`` runs shared by ``workers`` workers.

    A batch steps as long as its slowest member: batches of :data:`BATCH_SIZE`, but at
    least two per worker so no worker waits long for the last one.
    """
    return max(1, min(BATCH_SIZE, -(-runs // (2 * workers))))


def in_batches[T](
    items: Sequence[T],
    keys: Sequence[Hashable | None],
    size: int,
    samples: Sequence[int] | None = None,
) -> list[list[T]]:
    """The items in batches: equal keys together, at most ``size`` to a batch.

    Args:
        items: What to batch (runs, jobs).
        keys: Each item's batch key; an item whose key is ``None`` is a batch of its own.
        size: Most items to a batch.
        samples: When given, each item's vessel-steps run alone (vessels × (steps + 1)):
            a group is then ordered by them (runs of like length share a batch, so few
            members wait frozen for a long one) and each batch holds at most
            :data:`MAX_BATCH_SAMPLES` of its longest member's times its members.

    Returns:
        The batches, groups in the order their first item comes, each group's items in
        their order (or by ``samples``, stably).
    """
    groups: dict[Hashable, list[int]] = {}
    for index, key in enumerate(keys):
        groups.setdefault(index if key is None else ("key", key), []).append(index)
    result = []
    for group in groups.values():
        if samples is not None:
            group = sorted(group, key=lambda index: samples[index])
        chunk: list[int] = []
        for index in group:
            longest = 0 if samples is None else samples[index]  # the group is ascending
            if chunk and (len(chunk) == size or (len(chunk) + 1) * longest > MAX_BATCH_SAMPLES):
                result.append([items[i] for i in chunk])
                chunk = []
            chunk.append(index)
        result.append([items[i] for i in chunk])
    return result
