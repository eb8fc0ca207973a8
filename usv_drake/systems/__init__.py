"""Thin Drake ``LeafSystem`` wrappers, one concept a file; the mathematics is in ``model/``."""

from usv_drake.systems.comm_link import CommLink
from usv_drake.systems.follower import FollowerController
from usv_drake.systems.leader import LeaderController
from usv_drake.systems.plant import STATE_SIZE, UsvPlant
from usv_drake.systems.sensor import ObstacleSensor

__all__ = [
    "STATE_SIZE",
    "CommLink",
    "FollowerController",
    "LeaderController",
    "ObstacleSensor",
    "UsvPlant",
]
