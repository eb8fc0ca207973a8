"""The built-in vessel models, registered on import (see ``usv_drake.scenario.vessel_model``).

``kinematic`` first: registration order is the order in which the models are listed.
"""

from usv_drake.wiring.vessel_models.kinematic import KINEMATIC
from usv_drake.wiring.vessel_models.otter import OTTER

__all__ = ["KINEMATIC", "OTTER"]
