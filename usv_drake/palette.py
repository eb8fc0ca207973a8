"""One colour per vessel, the same in Meshcat, in every figure and in the legend.

The leader has its own colour, which no follower ever gets, so it stands out in every view.
"""

#: The leader's colour (a strong red).
LEADER_COLOR = "#d62728"

#: Followers take these in fleet order, cycling (matplotlib's tab10 without its red).
FOLLOWER_COLORS = (
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
    "#17becf",
)

#: Obstacles, goal and communication edges.
OBSTACLE_COLOR = "#4d4d4d"
GOAL_COLOR = "#2ca02c"
EDGE_COLOR = "#3b5b92"


def vessel_colors(count: int, leader: int) -> list[str]:
    """The colour of each vessel, as ``#rrggbb``.

    Args:
        count: Number of vessels.
        leader: Index of the leader.

    Returns:
        ``count`` colours in fleet order; the leader's is :data:`LEADER_COLOR`.
    """
    colors = []
    follower = 0
    for i in range(count):
        if i == leader:
            colors.append(LEADER_COLOR)
        else:
            colors.append(FOLLOWER_COLORS[follower % len(FOLLOWER_COLORS)])
            follower += 1
    return colors


def rgb(color: str) -> tuple[float, float, float]:
    """``#rrggbb`` as three floats in ``[0, 1]``."""
    return tuple(int(color[k : k + 2], 16) / 255.0 for k in (1, 3, 5))
