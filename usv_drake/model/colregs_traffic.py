"""Seeded random encounters of the five COLREGs types, as DNV trafficgen draws them.

trafficgen (Pedersen et al., ICMASS 2023; ``encounter.assign_beta`` and
``assign_sog_to_target_ship``) draws, per desired type, the target's relative bearing
``β`` and its speed as a multiple of the own ship's, and places it so that it meets the
own ship (``maxMeetingDistance`` 0: a collision course) after a set time; the encounter is
kept only when :func:`usv_drake.model.colregs_encounters.classify` gives the type asked
for. This module does the same with NumPy's seeded generator: trafficgen itself
writes lat/lon traffic-situation files through its own ship and settings models, which
is far more than a few numbers per run (docs/colregs.md).

The own ship sails north (``+y``) from the origin at ``own_speed``; distances are metres
of the scenario.
"""

import math
from dataclasses import dataclass

import numpy as np

from usv_drake.model import ieee_math
from usv_drake.model.colregs_encounters import (
    CROSSING_GIVE_WAY,
    CROSSING_STAND_ON,
    DEGREES,
    HEAD_ON,
    OVERTAKEN,
    OVERTAKING,
    EncounterThresholds,
    bearing_and_contact_angle,
    classify,
)

#: trafficgen's bearing ranges per type (degrees, clockwise from the own ship's course).
BEARING_RANGES = {
    HEAD_ON: (-5.0, 5.0),
    OVERTAKING: (-67.5, 67.5),
    OVERTAKEN: (112.5, 247.5),
    CROSSING_GIVE_WAY: (0.0, 112.5),
    CROSSING_STAND_ON: (-247.5, 5.0),
}

#: trafficgen's target speeds per type, as multiples of the own ship's.
SPEED_RANGES = {
    HEAD_ON: (0.5, 1.5),
    OVERTAKING: (0.25, 0.75),
    OVERTAKEN: (1.5, 2.0),
    CROSSING_GIVE_WAY: (0.5, 1.5),
    CROSSING_STAND_ON: (0.5, 1.5),
}

#: Draws tried before giving up on a type (each draw costs microseconds).
MAX_DRAWS = 10_000


@dataclass(frozen=True)
class Encounter:
    """One target's start, heading and speed, meeting the own ship at ``meeting_time``."""

    kind: str
    position: tuple[float, float]
    heading: float
    speed: float
    meeting_time: float
    bearing: float


def random_encounter(
    kind: str,
    seed: int,
    own_speed: float,
    start_range: float,
    thresholds: EncounterThresholds | None = None,
    max_meeting_time: float = math.inf,
) -> Encounter:
    """A seeded encounter of ``kind``, the target ``start_range`` away at ``t = 0``.

    The target starts at relative bearing ``β`` and range ``start_range`` and heads for the
    point the own ship reaches at the meeting time, at ``s`` times the own ship's speed;
    ``β`` and ``s`` are drawn from trafficgen's ranges (the lower speed raised to the least
    that can meet, as trafficgen does), and the draw is repeated until the geometry is
    classified as ``kind`` and the ships meet within ``max_meeting_time`` (which bounds a
    run's length: a slow overtaking can take many times longer than a head-on encounter).

    Raises:
        ValueError: For an unknown kind, or when no draw of ``MAX_DRAWS`` fits.
    """
    if kind not in BEARING_RANGES:
        raise ValueError(f"unknown encounter type {kind!r}; one of {', '.join(BEARING_RANGES)}")
    thresholds = thresholds or EncounterThresholds()
    rng = np.random.default_rng(seed)
    low, high = BEARING_RANGES[kind]
    s_low, s_high = SPEED_RANGES[kind]
    for _ in range(MAX_DRAWS):
        beta = float(rng.uniform(low, high)) % 360.0
        ratio = float(rng.uniform(s_low, s_high))
        # Own ship at (0, U t); target from P = R (sin β, cos β) (east, north) to M = (0, D)
        # with D = U t_m and |M - P| = s U t_m: with R = 1, t_m solves
        # (U² - s² U²) t_m² - 2 U cos β t_m + 1 = 0.
        b = beta / DEGREES
        cos_b, sin_b = ieee_math.cos(b), ieee_math.sin(b)
        a = own_speed * own_speed * (1.0 - ratio * ratio)
        half_b = -own_speed * cos_b
        roots = []
        if a == 0.0:
            if half_b < 0.0:
                roots = [-1.0 / (2.0 * half_b)]
        else:
            disc = half_b * half_b - a
            if disc >= 0.0:
                root = math.sqrt(disc)
                roots = [r for r in ((-half_b - root) / a, (-half_b + root) / a) if r > 0.0]
        for unit_time in sorted(roots):
            meeting = unit_time * start_range
            if meeting > max_meeting_time:
                continue
            px, py = start_range * sin_b, start_range * cos_b
            mx, my = 0.0, own_speed * meeting
            heading = ieee_math.atan2(my - py, mx - px)
            got_beta, alpha = bearing_and_contact_angle((0.0, 0.0), math.pi / 2, (px, py), heading)
            if classify(got_beta, alpha, thresholds) == kind:
                return Encounter(kind, (px, py), heading, ratio * own_speed, meeting, got_beta)
    raise ValueError(f"no {kind} encounter found in {MAX_DRAWS} draws")
