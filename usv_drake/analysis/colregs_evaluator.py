"""An open COLREGs evaluator: per vessel of the formation and per target ship, from tracks.

For every (vessel, target) pair it finds the closest point of approach, the encounter type
at first detection, what the vessel owed (give way, stand on or nothing) and whether it
did so: a give-way manoeuvre to starboard, begun in time, readily apparent (Rule 8), not
crossing ahead (Rules 13 and 15); a stand-on vessel keeping course and speed until close
quarters (Rule 17). The scores follow the form of Woerner et al. (2019) as I. B. Hagen's
AutoVerification code implements it (range and pose safety at CPA, delay and
non-apparent penalties, rule penalties); docs/colregs.md gives every definition and its
source. All arithmetic is ``+ - * / sqrt`` and :mod:`usv_drake.model.ieee_math`.

Tracks are sampled: positions and velocities at times ``t``. Between samples a ship
moves in a straight line, so the CPA is exact for piecewise-straight tracks.
"""

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from usv_drake.analysis.colregs_params import EvaluatorParams
from usv_drake.model import ieee_math
from usv_drake.model.colregs_encounters import (
    CROSSING_GIVE_WAY,
    DEGREES,
    GIVE_WAY_TYPES,
    HEAD_ON,
    NO_ENCOUNTER,
    OVERTAKING,
    STAND_ON_TYPES,
    bearing_and_contact_angle,
    classify,
    straight_line_cpa,
    wrap_degrees_180,
)

GIVE_WAY, STAND_ON, NO_DUTY = "give_way", "stand_on", "none"

#: Below this speed (m/s) a ship has no course; a target slower than this at detection is
#: a fixed obstacle to the rules.
STILL_SPEED = 1e-9


@dataclass(frozen=True)
class ShipTrack:
    """One ship's sampled track.

    Attributes:
        name: Its name in the tables.
        position: ``(T, 2)`` positions (m).
        velocity: ``(T, 2)`` velocities over ground (m/s); the course is their direction.
        radius: Hull radius (m): surfaces that touch are a collision whatever the threshold.
    """

    name: str
    position: np.ndarray
    velocity: np.ndarray
    radius: float = 0.0


@dataclass
class EncounterScore:
    """One vessel's encounter with one target: what happened and how it scores.

    Angles are degrees, clockwise (starboard positive); course changes are relative to the
    course at detection. Times are the run's (s); ranges are centre to centre (m).
    """

    vessel: str
    target: str
    encounter: str = NO_ENCOUNTER
    duty: str = NO_DUTY
    risk: bool = False
    detection_time: float | None = None
    detection_range: float | None = None
    bearing_at_detection: float | None = None
    contact_angle_at_detection: float | None = None
    predicted_dcpa: float | None = None
    cpa_distance: float = math.inf
    cpa_time: float = 0.0
    bearing_at_cpa: float = 0.0
    contact_angle_at_cpa: float = 0.0
    collision: bool = False
    near_miss: bool = False
    manoeuvre_time: float | None = None
    manoeuvre_range: float | None = None
    turn: str = "none"
    largest_starboard_change: float = 0.0
    largest_port_change: float = 0.0
    speed_reduction: float = 0.0
    speed_increase: float = 0.0
    starboard: bool | None = None
    apparent: bool | None = None
    timely: bool | None = None
    crossed_ahead: bool | None = None
    stood_on: bool | None = None
    excused_by_give_way: bool = False
    safety_score: float = 1.0
    rule_score: float = 1.0
    penalties: dict[str, float] = field(default_factory=dict)
    passed: bool = True
    failures: list[str] = field(default_factory=list)

    def as_dict(self) -> dict:
        """The fields as JSON-ready values (an infinite CPA as None)."""
        values = asdict(self)
        if not math.isfinite(self.cpa_distance):
            values["cpa_distance"] = None
        return values


def _speed(v: np.ndarray) -> np.ndarray:
    return np.sqrt(v[..., 0] * v[..., 0] + v[..., 1] * v[..., 1])


def closest_approach(
    t: np.ndarray, own: np.ndarray, target: np.ndarray
) -> tuple[float, float, int, float]:
    """The CPA of two sampled tracks, straight between samples.

    Args:
        t: Times ``(T,)``.
        own: Own positions ``(T, 2)``.
        target: Target positions ``(T, 2)``.

    Returns:
        ``(distance, time, segment, fraction)``: the segment ``k`` (from sample ``k`` to
        ``k + 1``) and the fraction along it where the distance is least (the first such).
    """
    relative = target - own
    if len(t) == 1:
        r = relative[0]
        return math.sqrt(r[0] * r[0] + r[1] * r[1]), float(t[0]), 0, 0.0
    start, step = relative[:-1], relative[1:] - relative[:-1]
    length_squared = step[:, 0] * step[:, 0] + step[:, 1] * step[:, 1]
    dot = start[:, 0] * step[:, 0] + start[:, 1] * step[:, 1]
    moving = length_squared > 0.0
    fraction = np.where(moving, -dot / np.where(moving, length_squared, 1.0), 0.0)
    fraction = np.minimum(np.maximum(fraction, 0.0), 1.0)
    closest = start + fraction[:, None] * step
    distance = np.sqrt(closest[:, 0] * closest[:, 0] + closest[:, 1] * closest[:, 1])
    k = int(np.argmin(distance))
    time = float(t[k] + fraction[k] * (t[k + 1] - t[k]))
    return float(distance[k]), time, k, float(fraction[k])


def range_score(r: float, p: EvaluatorParams) -> float:
    """``S_r``: 1 at the preferred CPA or beyond, falling by ``γ_min, γ_nm, γ_col`` to 0."""
    if r >= p.preferred_cpa:
        return 1.0
    if r >= p.minimum_cpa:
        return 1.0 - p.gamma_min * (p.preferred_cpa - r) / (p.preferred_cpa - p.minimum_cpa)
    if r >= p.near_miss:
        return 1.0 - p.gamma_min - p.gamma_nm * (p.minimum_cpa - r) / (p.minimum_cpa - p.near_miss)
    if r >= p.collision:
        drop = p.gamma_col * (p.near_miss - r) / (p.near_miss - p.collision)
        return max(0.0, 1.0 - p.gamma_min - p.gamma_nm - drop)
    return 0.0


def _pose_factor(angle: float, cut: float) -> float:
    """``(1 - cos a) / (1 - cos a_cut)``, 1 from the cut on: a ship abeam scores fully."""
    if abs(angle) >= cut:
        return 1.0
    return (1.0 - ieee_math.cos(angle / DEGREES)) / (1.0 - ieee_math.cos(cut / DEGREES))


def pose_score(bearing: float, contact_angle: float, p: EvaluatorParams) -> float:
    """``S_Θ = γ_α S_α + γ_β S_β`` of the relative bearing and contact angle at CPA."""
    s_alpha = _pose_factor(wrap_degrees_180(contact_angle), p.alpha_cut)
    s_beta = _pose_factor(wrap_degrees_180(bearing), p.beta_cut)
    return p.gamma_alpha * s_alpha + p.gamma_beta * s_beta


def safety_score(r: float, bearing: float, contact_angle: float, p: EvaluatorParams) -> float:
    """``S_safety = s_r S_r + s_Θ S_Θ'`` (0 for a collision).

    The pose counts only close in: ``S_Θ' = S_Θ + (1 - S_Θ) w`` with ``w`` rising from 0 at
    the minimum CPA to 1 at the preferred CPA, so a pass at the preferred distance or
    beyond scores 1 whatever its pose, and the score is continuous in the range.
    """
    if r < p.collision:
        return 0.0
    pose = pose_score(bearing, contact_angle, p)
    far = _ramp(r, p.minimum_cpa, p.preferred_cpa)
    pose = pose + (1.0 - pose) * far
    return p.range_weight * range_score(r, p) + p.pose_weight * pose


def _course_at(velocity: np.ndarray, k: int) -> float:
    """The course (rad) of sample ``k`` of a velocity track."""
    return ieee_math.atan2(float(velocity[k, 1]), float(velocity[k, 0]))


def _course_changes(velocity: np.ndarray, reference: float) -> np.ndarray:
    """Course change from ``reference`` (rad), degrees clockwise (starboard positive)."""
    course = ieee_math.atan2_array(velocity[:, 1], velocity[:, 0])
    change = (reference - course) * DEGREES
    return (change + 180.0) % 360.0 - 180.0


def _crossed_ahead(own: np.ndarray, target: np.ndarray, target_velocity: np.ndarray) -> bool:
    """Whether the own ship crossed the target's course line ahead of the target's bow."""
    speed = _speed(target_velocity)
    still = speed <= STILL_SPEED
    unit = target_velocity / np.where(still, 1.0, speed)[:, None]
    rel = own - target
    along = rel[:, 0] * unit[:, 0] + rel[:, 1] * unit[:, 1]
    across = rel[:, 0] * unit[:, 1] - rel[:, 1] * unit[:, 0]
    for k in range(len(rel) - 1):
        if still[k] or not across[k] * across[k + 1] < 0.0:
            continue
        s = across[k] / (across[k] - across[k + 1])
        if along[k] + s * (along[k + 1] - along[k]) > 0.0:
            return True
    return False


def _ramp(value: float, low: float, high: float) -> float:
    """0 up to ``low``, 1 from ``high`` on, linear in between."""
    if value < low:
        return 0.0
    if value >= high:
        return 1.0
    return (value - low) / (high - low)


def evaluate_pair(
    t: np.ndarray,
    own: ShipTrack,
    target: ShipTrack,
    params: EvaluatorParams,
    detection: int | None = None,
    close_quarters: int | None = None,
    formation_duty: tuple[str, bool] | None = None,
) -> EncounterScore:
    """Scores one vessel's encounter with one target (before give-way compensation).

    Args:
        t: Sample times ``(T,)``.
        own: The vessel's track.
        target: The target's track.
        params: Thresholds and weights.
        detection: The sample at which the encounter is classified; unset: the first at
            which this vessel is under way within the detection range of the target.
        close_quarters: The first sample of stage 3 (a stand-on vessel may act from it);
            unset: the first at which this vessel is within the close-quarters range.
        formation_duty: The formation's ``(encounter type, risk of collision)`` for this
            target, which this vessel owes whatever its own geometry gives; unset: this
            vessel's own classification.

    Returns:
        The encounter's score.
    """
    p = params
    score = EncounterScore(vessel=own.name, target=target.name)
    distance, cpa_time, k, s = closest_approach(t, own.position, target.position)
    score.cpa_distance, score.cpa_time = distance, cpa_time
    at = own.position[k] + s * (own.position[min(k + 1, len(t) - 1)] - own.position[k])
    target_at = target.position[k] + s * (
        target.position[min(k + 1, len(t) - 1)] - target.position[k]
    )
    own_course = _course_at(own.velocity, k)
    target_course = _course_at(target.velocity, k)
    score.bearing_at_cpa, score.contact_angle_at_cpa = bearing_and_contact_angle(
        tuple(at.tolist()), own_course, tuple(target_at.tolist()), target_course
    )
    touching = distance <= own.radius + target.radius
    score.collision = bool(distance < p.collision or touching)
    score.near_miss = bool(not score.collision and distance < p.near_miss)
    score.safety_score = (
        0.0
        if score.collision
        else safety_score(distance, score.bearing_at_cpa, score.contact_angle_at_cpa, p)
    )
    score.rule_score = score.safety_score
    if score.collision:
        score.failures.append("collision")
    elif score.near_miss:
        score.failures.append("near miss")

    relative = target.position - own.position
    ranges = np.sqrt(relative[:, 0] * relative[:, 0] + relative[:, 1] * relative[:, 1])
    if detection is None:
        detection = _first_detection(own, target, p)
    elif detection < len(t):  # the formation's detection, once this vessel is under way
        under_way = np.flatnonzero(_under_way(own)[detection:])
        detection = detection + int(under_way[0]) if len(under_way) else None
    if detection is None or detection >= len(t):
        score.passed = not score.failures
        return score
    d = detection
    score.detection_time, score.detection_range = float(t[d]), float(ranges[d])
    own_speed0 = float(_speed(own.velocity[d]))
    target_speed0 = float(_speed(target.velocity[d]))
    if own_speed0 <= STILL_SPEED or target_speed0 <= STILL_SPEED:
        score.passed = not score.failures  # a fixed obstacle, or a ship not under way
        return score
    chi0 = _course_at(own.velocity, d)
    target_chi0 = _course_at(target.velocity, d)
    beta, alpha = bearing_and_contact_angle(
        tuple(own.position[d].tolist()), chi0, tuple(target.position[d].tolist()), target_chi0
    )
    score.bearing_at_detection, score.contact_angle_at_detection = beta, alpha
    score.encounter = classify(beta, alpha, p.thresholds)
    rel_v = target.velocity[d] - own.velocity[d]
    dcpa, _ = straight_line_cpa(tuple(relative[d].tolist()), tuple(rel_v.tolist()))
    score.predicted_dcpa = dcpa
    score.risk = bool(dcpa < p.risk_distance)
    if formation_duty is not None:
        score.encounter, score.risk = formation_duty
    if score.encounter == NO_ENCOUNTER or not score.risk:
        score.passed = not score.failures
        return score

    # The window in which the manoeuvre is judged: from detection to the CPA.
    last = max(d, min(k + (1 if s > 0.0 else 0), len(t) - 1))
    window = slice(d, last + 1)
    change = _course_changes(own.velocity[window], chi0)
    speed = _speed(own.velocity[window])
    score.largest_starboard_change = float(max(0.0, np.max(change)))
    score.largest_port_change = float(max(0.0, -np.min(change)))
    score.speed_reduction = float(max(0.0, (own_speed0 - np.min(speed)) / own_speed0))
    score.speed_increase = float(max(0.0, (np.max(speed) - own_speed0) / own_speed0))

    if score.encounter in GIVE_WAY_TYPES:
        score.duty = GIVE_WAY
        _score_give_way(score, t[window], ranges[window], change, speed, own_speed0, p)
        if score.encounter in (CROSSING_GIVE_WAY, OVERTAKING):
            score.crossed_ahead = _crossed_ahead(
                own.position[window], target.position[window], target.velocity[window]
            )
            weight = (
                p.gamma_ahead_crossing
                if score.encounter == CROSSING_GIVE_WAY
                else p.gamma_ahead_overtaking
            )
            score.penalties["ahead"] = weight if score.crossed_ahead else 0.0
            if score.crossed_ahead:
                score.failures.append("crossed ahead")
        if score.encounter == HEAD_ON:
            # Starboard to starboard: the target passes on the own ship's starboard side.
            starboard_pass = not score.collision and 0.0 < wrap_degrees_180(score.bearing_at_cpa)
            score.penalties["starboard_to_starboard"] = (
                p.gamma_starboard_to_starboard if starboard_pass else 0.0
            )
            if starboard_pass:
                score.failures.append("passed starboard to starboard")
        rule = score.safety_score * (1.0 - score.penalties["delay"])
        rule *= 1.0 - score.penalties["not_apparent"]
        for name in ("ahead", "non_starboard", "starboard_to_starboard"):
            rule -= score.penalties.get(name, 0.0)
        score.rule_score = min(1.0, max(0.0, rule))
    elif score.encounter in STAND_ON_TYPES:
        score.duty = STAND_ON
        if close_quarters is None:
            stage_two = ranges[window] >= p.close_quarters_range
        else:
            stage_two = np.arange(d, last + 1) < close_quarters
        course = np.abs(change[stage_two]) if np.any(stage_two) else np.zeros(1)
        speed_two = speed[stage_two] if np.any(stage_two) else np.array([own_speed0])
        worst_course = float(np.max(course))
        up = float(max(0.0, (np.max(speed_two) - own_speed0) / own_speed0))
        down = float(max(0.0, (own_speed0 - np.min(speed_two)) / own_speed0))
        score.penalties["course_change"] = p.gamma_stand_on_course * _ramp(
            worst_course, p.course_detectable, p.course_apparent
        )
        score.penalties["speed_up"] = p.gamma_stand_on_speed_up * _ramp(
            up, p.speed_detectable, p.speed_reduction_apparent
        )
        score.penalties["speed_down"] = p.gamma_stand_on_speed_down * _ramp(
            down, p.speed_detectable, p.speed_reduction_apparent
        )
        score.stood_on = bool(
            worst_course < p.course_detectable
            and up < p.speed_detectable
            and down < p.speed_detectable
        )
        _score_stand_on(score)
    score.passed = not score.failures
    return score


def _score_give_way(
    score: EncounterScore,
    t: np.ndarray,
    ranges: np.ndarray,
    change: np.ndarray,
    speed: np.ndarray,
    speed0: float,
    p: EvaluatorParams,
) -> None:
    """Onset, direction, timeliness and apparency of a give-way manoeuvre, with penalties."""
    course_onset = np.flatnonzero(np.abs(change) >= p.course_detectable)
    speed_onset = np.flatnonzero(np.abs(speed - speed0) >= p.speed_detectable * speed0)
    onsets = [int(o[0]) for o in (course_onset, speed_onset) if len(o)]
    if len(course_onset):
        first = float(change[course_onset[0]])
        score.turn = "starboard" if first > 0.0 else "port"
    detect_range = float(ranges[0])
    cpa_range = score.cpa_distance
    if onsets:
        onset = min(onsets)
        score.manoeuvre_time, score.manoeuvre_range = float(t[onset]), float(ranges[onset])
        span = detect_range - cpa_range
        delay = (detect_range - score.manoeuvre_range) / span if span > 0.0 else 0.0
        delay = min(1.0, max(0.0, delay))
        score.timely = bool(score.manoeuvre_range >= p.close_quarters_range)
    else:
        delay = 1.0
        score.timely = False
    score.penalties["delay"] = delay
    # Apparent: the larger of the course changes (either way) or the speed reduction.
    largest = max(score.largest_starboard_change, score.largest_port_change)
    ratio = largest / p.course_apparent
    course_penalty = p.gamma_not_apparent_course * max(0.0, 1.0 - ratio * ratio)
    speed_penalty = p.gamma_not_apparent_speed * max(
        0.0, 1.0 - score.speed_reduction / p.speed_reduction_apparent
    )
    score.penalties["not_apparent"] = min(course_penalty, speed_penalty)
    score.apparent = bool(
        largest >= p.course_apparent or score.speed_reduction >= p.speed_reduction_apparent
    )
    needs_starboard = score.encounter != OVERTAKING or p.overtaking_needs_starboard
    score.starboard = bool(
        score.turn == "starboard" and score.largest_starboard_change >= p.starboard_limit
    )
    non_starboard = needs_starboard and not score.starboard
    score.penalties["non_starboard"] = p.gamma_non_starboard if non_starboard else 0.0
    if not score.timely:
        score.failures.append("late" if onsets else "no manoeuvre")
    if onsets and not score.apparent:
        score.failures.append("not readily apparent")
    if non_starboard:
        score.failures.append("turned to port" if score.turn == "port" else "no starboard turn")


def _score_stand_on(score: EncounterScore, compensation: float = 1.0) -> None:
    """The stand-on score ``S17 = S_safety - Σ γ P``, the penalties scaled by ``compensation``."""
    total = sum(score.penalties[n] for n in ("course_change", "speed_up", "speed_down"))
    score.rule_score = min(1.0, max(0.0, score.safety_score - compensation * total))
    score.failures = [f for f in score.failures if f != "did not stand on"]
    if not score.stood_on and not score.excused_by_give_way:
        score.failures.append("did not stand on")


@dataclass
class ColregsEvaluation:
    """Every encounter of a run, and the run's verdict.

    Attributes:
        encounters: One score per (vessel, target), vessels in fleet order.
        params: The parameters used.
    """

    encounters: list[EncounterScore]
    params: EvaluatorParams

    @property
    def passed(self) -> bool:
        """Every encounter passed."""
        return all(e.passed for e in self.encounters)

    @property
    def score(self) -> float:
        """The overall score: the worst encounter's rule score (1 with no encounters)."""
        return min((e.rule_score for e in self.encounters), default=1.0)

    @property
    def mean_score(self) -> float:
        """The mean rule score over the encounters (1 with none)."""
        if not self.encounters:
            return 1.0
        return math.fsum(e.rule_score for e in self.encounters) / len(self.encounters)

    @property
    def min_cpa(self) -> float:
        """The smallest CPA of any vessel to any target (m)."""
        return min((e.cpa_distance for e in self.encounters), default=math.inf)

    def count(self, attribute: str) -> int:
        """How many encounters have ``attribute`` true (``collision``, ``near_miss``)."""
        return sum(1 for e in self.encounters if getattr(e, attribute))

    def as_dict(self) -> dict:
        """The evaluation as JSON-ready values."""
        return {
            "passed": self.passed,
            "score": self.score,
            "mean_score": self.mean_score,
            "min_cpa": None if not math.isfinite(self.min_cpa) else self.min_cpa,
            "collisions": self.count("collision"),
            "near_misses": self.count("near_miss"),
            "encounters": [e.as_dict() for e in self.encounters],
            "params": self.params.as_dict(),
        }


#: A vessel is under way from this share of its median speed on (a *choice*).
UNDER_WAY = 0.9


def _under_way(vessel: ShipTrack) -> np.ndarray:
    """Samples at which a vessel is under way: at least 0.9 of its median speed.

    A fleet starts at rest; an encounter detected while it gathers way is classified once
    it sails at about its speed (its course and speed are then the ones the rules speak
    of: a half-speed own ship would see a slower ship ahead as no risk).
    """
    speed = _speed(vessel.velocity)
    return speed >= UNDER_WAY * float(np.median(speed))


def _first_within(
    vessel: ShipTrack, target: ShipTrack, distance: float, under_way: bool
) -> int | None:
    """The first sample at which ``vessel`` is within ``distance`` of ``target``."""
    relative = target.position - vessel.position
    ranges = np.sqrt(relative[:, 0] * relative[:, 0] + relative[:, 1] * relative[:, 1])
    inside = ranges <= distance
    if under_way:
        inside &= _under_way(vessel)
    found = np.flatnonzero(inside)
    return int(found[0]) if len(found) else None


def _first_detection(vessel: ShipTrack, target: ShipTrack, p: EvaluatorParams) -> int | None:
    """The first sample at which ``vessel`` is under way within the detection range."""
    return _first_within(vessel, target, p.detection_range, under_way=True)


def evaluate_tracks(
    t: np.ndarray,
    vessels: list[ShipTrack],
    targets: list[ShipTrack],
    params: EvaluatorParams | None = None,
    leader: int = 0,
) -> ColregsEvaluation:
    """Scores every vessel of a formation against every target ship.

    With ``formation_detection`` (the default), the formation is one own ship: every
    vessel's encounter with a target is classified at the first sample at which any
    vessel of the formation detects it, and stage 3 (when a stand-on vessel may act)
    begins for all when the first is that close. With ``formation_encounter`` (the
    default) it also has one duty per target: the encounter type and the risk of
    collision the leader's geometry gives, owed by every vessel. (Classified from its own
    position, a follower abeam of the leader sees a head-on ship a degree or two off the
    leader's bearing, so near the 5° head-on sector's edge it would owe a stand-on while
    the formation gives way.)

    A stand-on vessel that owes a give-way manoeuvre to another ship whose judged window
    overlaps this one's is excused from standing on (Rule 17 yields to its duty to keep
    out of the way); it keeps ``gamma_give_way_compensation`` of the stand-on penalties.

    Args:
        t: Sample times ``(T,)``, increasing.
        vessels: The formation's tracks.
        targets: The target ships' tracks.
        params: Thresholds and weights; default :class:`EvaluatorParams` ().
        leader: Index in ``vessels`` of the formation's leader.

    Returns:
        The evaluation.

    Raises:
        ValueError: When the tracks do not all have ``T`` samples, or ``leader`` is not
            an index of ``vessels``.
    """
    params = EvaluatorParams() if params is None else params
    t = np.asarray(t, dtype=float)
    if vessels and not 0 <= leader < len(vessels):
        raise ValueError(f"leader {leader} is not one of the {len(vessels)} vessels")
    for track in (*vessels, *targets):
        if track.position.shape != (len(t), 2) or track.velocity.shape != (len(t), 2):
            raise ValueError(
                f"{track.name}: positions and velocities must be ({len(t)}, 2), got "
                f"{track.position.shape} and {track.velocity.shape}"
            )
    detections = [None] * len(targets)
    close = [None] * len(targets)
    if params.formation_detection:
        for k, target in enumerate(targets):
            first = [_first_detection(vessel, target, params) for vessel in vessels]
            found = [f for f in first if f is not None]
            detections[k] = min(found) if found else None
            first = [
                _first_within(vessel, target, params.close_quarters_range, under_way=False)
                for vessel in vessels
            ]
            found = [f for f in first if f is not None]
            close[k] = min(found) if found else len(t)
    duties: list[tuple[str, bool] | None] = [None] * len(targets)
    rulings: list[EncounterScore] | None = None
    if params.formation_encounter and vessels:
        # The leader's own scores: its duty is the formation's.
        rulings = [
            evaluate_pair(t, vessels[leader], target, params, detections[k], close[k])
            for k, target in enumerate(targets)
        ]
        duties = [(r.encounter, r.risk) if r.detection_time is not None else None for r in rulings]
    encounters = []
    for index, vessel in enumerate(vessels):
        if rulings is not None and index == leader:
            own = rulings
        else:
            own = [
                evaluate_pair(t, vessel, target, params, detections[k], close[k], duties[k])
                for k, target in enumerate(targets)
            ]
        for e in own:
            if e.duty != STAND_ON or e.stood_on:
                continue
            end = e.cpa_time
            owed = any(
                g.duty == GIVE_WAY
                and g.risk
                and g.detection_time is not None
                and g.detection_time <= end
                and g.cpa_time >= e.detection_time
                for g in own
            )
            if owed:
                e.excused_by_give_way = True
                _score_stand_on(e, params.gamma_give_way_compensation)
                e.passed = not e.failures
        encounters.extend(own)
    return ColregsEvaluation(encounters, params)
