"""COLREGs encounter types from relative bearing and contact angle (Rules 13, 14 and 15).

The frame is the scenario's: ``x`` east, ``y`` north, angles counter-clockwise from ``x``
in radians. Seamanship counts angles clockwise in degrees, so the two angles here are
clockwise, starboard positive:

- the **relative bearing** ``β`` of the target, seen from the own ship and measured from
  the own ship's course, in ``[0, 360)``;
- the **contact angle** ``α``, the bearing of the own ship seen from the target and
  measured from the target's course, in ``[-180, 180)``.

The sectors are DNV trafficgen's (``encounter.determine_colreg``; Pedersen et al.,
ICMASS 2023, Table 1), tested in its order, with its thresholds as parameters:

1. overtaken (own ship is the stand-on vessel of Rule 13): ``θ15_min < β < θ15_max`` and
   ``|α| ≤ θ13``;
2. overtaking (own ship gives way, Rule 13): ``θ15_min < α mod 360 < θ15_max`` and
   ``|β| ≤ θ13`` (``β`` in ``[-180, 180)``);
3. head-on (Rule 14): ``|β| ≤ θ14`` and ``|α| ≤ θ14``;
4. crossing, give-way (Rule 15, target on the starboard side): ``0 < β < θ15_min`` and
   ``-θ15_min < α ≤ θ15crit``;
5. crossing, stand-on (target on the port side): ``0 < α mod 360 < θ15_min`` and
   ``-θ15_min < β ≤ θ15crit``;
6. otherwise no encounter under these rules.
"""

import math
from dataclasses import dataclass

import numpy as np

from usv_drake.model import ieee_math

#: Degrees per radian; the conversions are one multiplication (exact rules, fixed bits).
DEGREES = 180.0 / math.pi

#: The encounter types, as the evaluator's tables name them.
HEAD_ON = "head_on"
CROSSING_GIVE_WAY = "crossing_give_way"
CROSSING_STAND_ON = "crossing_stand_on"
OVERTAKING = "overtaking"
OVERTAKEN = "overtaken"
NO_ENCOUNTER = "none"
ENCOUNTER_TYPES = (HEAD_ON, CROSSING_GIVE_WAY, CROSSING_STAND_ON, OVERTAKING, OVERTAKEN)

#: Types in which the own ship must keep out of the way (Rules 13, 14, 15 and 16).
GIVE_WAY_TYPES = (HEAD_ON, CROSSING_GIVE_WAY, OVERTAKING)

#: Types in which the own ship keeps its course and speed (Rule 17).
STAND_ON_TYPES = (CROSSING_STAND_ON, OVERTAKEN)


@dataclass(frozen=True)
class EncounterThresholds:
    """The sector limits of the classification (degrees), trafficgen's defaults.

    Attributes:
        overtaking: ``θ13``: how far off the other's stern line an overtaking ship may
            come up (trafficgen ``theta13Criteria``, 67.5°).
        head_on: ``θ14``: reciprocal or nearly reciprocal courses (``theta14Criteria``, 5°).
        crossing: ``θ15crit``: the crossing aspect limit (``theta15Criteria``, 5°).
        aft_sector: ``[θ15_min, θ15_max]``: 22.5° abaft the beam on either side
            (``theta15``, 112.5° and 247.5°).
    """

    overtaking: float = 67.5
    head_on: float = 5.0
    crossing: float = 5.0
    aft_sector: tuple[float, float] = (112.5, 247.5)


def wrap_degrees_360(angle: float) -> float:
    """``angle`` in ``[0, 360)``."""
    wrapped = angle % 360.0
    return 0.0 if wrapped == 360.0 else wrapped


def wrap_degrees_180(angle: float) -> float:
    """``angle`` in ``[-180, 180)``."""
    return wrap_degrees_360(angle + 180.0) - 180.0


def bearing_and_contact_angle(
    own_position: tuple[float, float],
    own_course: float,
    target_position: tuple[float, float],
    target_course: float,
) -> tuple[float, float]:
    """``(β, α)`` in degrees, clockwise: the target's relative bearing and its contact angle.

    Args:
        own_position: ``(x, y)`` of the own ship (m).
        own_course: Its course, counter-clockwise from ``x`` (rad).
        target_position: ``(x, y)`` of the target (m).
        target_course: Its course (rad).

    Returns:
        ``β`` in ``[0, 360)`` and ``α`` in ``[-180, 180)``.
    """
    dx = target_position[0] - own_position[0]
    dy = target_position[1] - own_position[1]
    to_target = ieee_math.atan2(dy, dx)
    to_own = ieee_math.atan2(-dy, -dx)
    # Clockwise from the course: the course minus the direction, in degrees.
    beta = wrap_degrees_360((own_course - to_target) * DEGREES)
    alpha = wrap_degrees_180((target_course - to_own) * DEGREES)
    return beta, alpha


def classify(beta: float, alpha: float, thresholds: EncounterThresholds) -> str:
    """The encounter type of a target at relative bearing ``β`` and contact angle ``α``.

    Args:
        beta: Relative bearing of the target (degrees, clockwise, any range).
        alpha: Contact angle (degrees, clockwise, any range).
        thresholds: The sector limits.

    Returns:
        One of :data:`ENCOUNTER_TYPES`, or :data:`NO_ENCOUNTER`.
    """
    aft_min, aft_max = thresholds.aft_sector
    beta_360 = wrap_degrees_360(beta)
    beta_180 = wrap_degrees_180(beta)
    alpha_360 = wrap_degrees_360(alpha)
    alpha_180 = wrap_degrees_180(alpha)
    if aft_min < beta_360 < aft_max and abs(alpha_180) <= thresholds.overtaking:
        return OVERTAKEN
    if aft_min < alpha_360 < aft_max and abs(beta_180) <= thresholds.overtaking:
        return OVERTAKING
    if abs(beta_180) <= thresholds.head_on and abs(alpha_180) <= thresholds.head_on:
        return HEAD_ON
    if 0.0 < beta_360 < aft_min and -aft_min < alpha_180 <= thresholds.crossing:
        return CROSSING_GIVE_WAY
    if 0.0 < alpha_360 < aft_min and -aft_min < beta_180 <= thresholds.crossing:
        return CROSSING_STAND_ON
    return NO_ENCOUNTER


def straight_line_cpa(
    relative_position: tuple[float, float], relative_velocity: tuple[float, float]
) -> tuple[float, float]:
    """``(DCPA, TCPA)`` of two ships holding course and speed, from now on.

    ``TCPA = -(r·v)/|v|²`` clipped at 0 (a CPA in the past is now), ``DCPA = |r + v·TCPA|``.

    Args:
        relative_position: Target minus own position (m).
        relative_velocity: Target minus own velocity (m/s).

    Returns:
        The distance (m) and time (s) of the closest point of approach.
    """
    rx, ry = relative_position
    vx, vy = relative_velocity
    speed_squared = vx * vx + vy * vy
    tcpa = 0.0
    if speed_squared > 0.0:
        tcpa = ieee_math.maximum(-(rx * vx + ry * vy) / speed_squared, 0.0)
    cx, cy = rx + vx * tcpa, ry + vy * tcpa
    return math.sqrt(cx * cx + cy * cy), tcpa


def course_of(velocity: np.ndarray) -> np.ndarray:
    """Course over ground ``atan2(vy, vx)`` (rad) of velocities ``(..., 2)``."""
    velocity = np.asarray(velocity, dtype=float)
    return ieee_math.atan2_array(velocity[..., 1], velocity[..., 0])
