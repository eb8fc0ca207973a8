"""The mathematics of usv_drake, as pure NumPy functions (no Drake import).

Every Drake system, the plots and any vectorised mode call these functions; none re-derives
a formula. Vectors are arrays whose last axis has length 2 (x, y), so each function works
for one vessel (shape ``(2,)``) and for a whole fleet (shape ``(N, 2)``) alike.
"""

from usv_drake.laws.attraction import goal_attraction, goal_attraction_potential
from usv_drake.laws.consensus import consensus_term, edge_weight, saturate
from usv_drake.laws.escape import random_kick, should_escape
from usv_drake.laws.limits import confine
from usv_drake.laws.repulsion import (
    LAWS,
    RepulsionParams,
    repulsion,
    traditional_repulsion,
    traditional_repulsion_potential,
)

__all__ = [
    "LAWS",
    "RepulsionParams",
    "confine",
    "consensus_term",
    "edge_weight",
    "goal_attraction",
    "goal_attraction_potential",
    "random_kick",
    "repulsion",
    "saturate",
    "should_escape",
    "traditional_repulsion",
    "traditional_repulsion_potential",
]
