"""The built-in controller pairs, registered on import (see ``usv_drake.scenario.controller``)."""

from usv_drake.wiring.controllers.colregs import COLREGS
from usv_drake.wiring.controllers.paper import PAPER

__all__ = ["COLREGS", "PAPER"]
