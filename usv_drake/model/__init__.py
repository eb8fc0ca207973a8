"""The mathematics of usv_drake, as pure NumPy functions (no Drake import).

Every Drake system, the plots and any vectorised mode call these functions; none re-derives
a formula. The repulsion laws and the escape strategies are objects, registered by the
names scenarios use in :data:`LAWS` and :data:`ESCAPES`. Vectors are arrays whose last axis
has length 2 (x, y), so each function works for one vessel (shape ``(2,)``) and for a whole
fleet (shape ``(N, 2)``) alike.
"""

from usv_drake.model.attraction import goal_attraction, goal_attraction_potential
from usv_drake.model.consensus import consensus_term, edge_weight, saturate
from usv_drake.model.escape import (
    ESCAPES,
    EscapeStrategy,
    NoEscape,
    RandomKick,
    TangentEscape,
    escape_command,
    escape_side,
    next_escape_state,
    random_kick,
    should_escape,
    should_leave_escape,
    tangent_push,
)
from usv_drake.model.limits import confine
from usv_drake.model.orca import OrcaLaw
from usv_drake.model.repulsion import (
    LAWS,
    ImprovedLaw,
    RepulsionLaw,
    RepulsionParams,
    SensorWeightedLaw,
    TraditionalLaw,
    improved_repulsion,
    improved_repulsion_potential,
    repulsion,
    sensor_weighted_repulsion,
    sensor_weighted_repulsion_potential,
    traditional_repulsion,
    traditional_repulsion_potential,
)

__all__ = [
    "ESCAPES",
    "LAWS",
    "EscapeStrategy",
    "ImprovedLaw",
    "NoEscape",
    "OrcaLaw",
    "RandomKick",
    "RepulsionLaw",
    "RepulsionParams",
    "SensorWeightedLaw",
    "TangentEscape",
    "TraditionalLaw",
    "confine",
    "consensus_term",
    "edge_weight",
    "escape_command",
    "escape_side",
    "goal_attraction",
    "goal_attraction_potential",
    "improved_repulsion",
    "improved_repulsion_potential",
    "next_escape_state",
    "random_kick",
    "repulsion",
    "saturate",
    "sensor_weighted_repulsion",
    "sensor_weighted_repulsion_potential",
    "should_escape",
    "should_leave_escape",
    "tangent_push",
    "traditional_repulsion",
    "traditional_repulsion_potential",
]
