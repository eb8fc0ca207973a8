"""The COLREGs evaluator's parameters: thresholds, weights and the choices a source leaves open.

Defaults are the values of NTNU's colav-simulator ``config/evaluator.yaml`` (commit
``af85408``, MIT; the file's names are given per field) for ships of about 10 m/s, and
DNV trafficgen's sector limits (:class:`usv_drake.model.colregs_encounters.
EncounterThresholds`). A scenario scaled down from full-size ships evaluates with
:meth:`EvaluatorParams.scaled`, which multiplies every distance by the same factor (speeds
enter only as ratios, times are kept). Fields marked *choice* are this evaluator's own
decisions where the sources leave a detail open (docs/colregs.md says why).
"""

from dataclasses import dataclass, field, fields, replace

from usv_drake.model.colregs_encounters import EncounterThresholds

#: The fields that are distances (m), scaled together by :meth:`EvaluatorParams.scaled`.
DISTANCE_FIELDS = (
    "detection_range",
    "close_quarters_range",
    "preferred_cpa",
    "minimum_cpa",
    "near_miss",
    "collision",
    "risk_distance",
)


@dataclass(frozen=True)
class EvaluatorParams:
    """What the evaluator compares a run with.

    Attributes:
        detection_range: COLREGs apply from this range on: the encounter is classified at
            the first sample inside it (``r_colregs_2_max``, 2500 m).
        close_quarters_range: Stage 3 begins inside it; a give-way manoeuvre begun beyond
            it is in time, and a stand-on vessel may act inside it (``r_colregs_3_max``,
            1100 m).
        preferred_cpa: Preferred passing distance (``r_pref``, 190 m).
        minimum_cpa: Minimum acceptable passing distance (``r_min_cpa``, 100 m).
        near_miss: A CPA closer than this is a near miss (``r_nm``, 50 m).
        collision: A CPA closer than this is a collision (``r_col_cpa``, 30 m).
        risk_distance: *Choice*: risk of collision exists (Rule 7) when the straight-line
            DCPA at detection is below this (m); without it no manoeuvre is owed.
            Default ``r_pref``.
        course_detectable: Smallest detectable course change (``delta_course_md``, 2°).
        course_apparent: Course change that is readily apparent (Rule 8;
            ``delta_course_app``, 30°).
        starboard_limit: A turn counts as a starboard manoeuvre from this course change
            (``theta_sm_lim``, 10°).
        speed_detectable: Smallest detectable speed change, a fraction of the speed at
            detection (``delta_speed_md``, 0.2).
        speed_reduction_apparent: Speed reduction that is readily apparent, a fraction of
            the speed at detection (``delta_speed_reduction_app``, 0.5).
        gamma_min: Drop of the range score from ``r_pref`` to ``r_min`` (0.2).
        gamma_nm: Drop from ``r_min`` to ``r_nm`` (0.3).
        gamma_col: Drop from ``r_nm`` to ``r_col`` (0.5).
        gamma_alpha: Weight of the contact angle in the pose score (0.25).
        gamma_beta: Weight of the relative bearing in the pose score (0.75).
        alpha_cut: Contact angle (°) from which the pose is scored fully (``alpha_cut``, 90).
        beta_cut: Relative bearing (°) from which the pose is scored fully (``beta_cut``, 90).
        range_weight: ``s_r`` of ``S_safety = s_r S_r + s_Θ S_Θ`` (0.5, Hagen's code).
        pose_weight: ``s_Θ`` (0.5).
        gamma_ahead_overtaking: Severity of crossing ahead when overtaking (Rule 13; 0.3).
        gamma_ahead_crossing: Severity of crossing ahead in a crossing (Rule 15; 0.5).
        gamma_starboard_to_starboard: Severity of a starboard-to-starboard passing in a
            head-on encounter (``gamma_ho_sts``, 0.6).
        gamma_non_starboard: Severity of a give-way manoeuvre that is not to starboard
            (``gamma_ho_nsm``, 0.4; *choice*: applied to crossings too, Rule 15/16).
        gamma_not_apparent_course: Largest penalty of a non-apparent course change
            (``gamma_na_delta_chi``, 0.5).
        gamma_not_apparent_speed: Largest penalty of a non-apparent speed change
            (``gamma_na_delta_u``, 0.5).
        gamma_stand_on_course: Severity of a course change by the stand-on vessel
            (``gamma_so_delta_chi``, 0.5).
        gamma_stand_on_speed_up: Severity of a speed increase by it (0.25).
        gamma_stand_on_speed_down: Severity of a speed decrease by it (0.25).
        gamma_give_way_compensation: A stand-on vessel that must give way to another ship
            at the same time keeps this share of its stand-on penalties (``gamma_c``, 0.2).
        overtaking_needs_starboard: *Choice*: whether an overtaking vessel must turn to
            starboard (Rule 13 lets it pass on either side: False).
        formation_detection: *Choice*: the formation is one own ship: every vessel's
            encounter with a target is classified when the first vessel detects it (True);
            False: when the vessel itself does.
        formation_encounter: *Choice*: the formation has one duty per target, the
            encounter type and risk of collision of the leader's geometry at detection
            (True); False: each vessel's own.
        thresholds: The classification's sector limits (trafficgen's).
    """

    detection_range: float = 2500.0
    close_quarters_range: float = 1100.0
    preferred_cpa: float = 190.0
    minimum_cpa: float = 100.0
    near_miss: float = 50.0
    collision: float = 30.0
    risk_distance: float = 190.0
    course_detectable: float = 2.0
    course_apparent: float = 30.0
    starboard_limit: float = 10.0
    speed_detectable: float = 0.2
    speed_reduction_apparent: float = 0.5
    gamma_min: float = 0.2
    gamma_nm: float = 0.3
    gamma_col: float = 0.5
    gamma_alpha: float = 0.25
    gamma_beta: float = 0.75
    alpha_cut: float = 90.0
    beta_cut: float = 90.0
    range_weight: float = 0.5
    pose_weight: float = 0.5
    gamma_ahead_overtaking: float = 0.3
    gamma_ahead_crossing: float = 0.5
    gamma_starboard_to_starboard: float = 0.6
    gamma_non_starboard: float = 0.4
    gamma_not_apparent_course: float = 0.5
    gamma_not_apparent_speed: float = 0.5
    gamma_stand_on_course: float = 0.5
    gamma_stand_on_speed_up: float = 0.25
    gamma_stand_on_speed_down: float = 0.25
    gamma_give_way_compensation: float = 0.2
    overtaking_needs_starboard: bool = False
    formation_detection: bool = True
    formation_encounter: bool = True
    thresholds: EncounterThresholds = field(default_factory=EncounterThresholds)

    def scaled(self, length_scale: float) -> "EvaluatorParams":
        """The same thresholds for ships ``length_scale`` times the size (distances only).

        Raises:
            ValueError: When ``length_scale`` is not a positive finite number.
        """
        if not (length_scale > 0.0 and length_scale < float("inf")):
            raise ValueError(f"length scale must be positive and finite, got {length_scale}")
        return replace(self, **{n: getattr(self, n) * length_scale for n in DISTANCE_FIELDS})

    def as_dict(self) -> dict:
        """Every parameter by name (the thresholds as a nested mapping)."""
        values = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "thresholds"}
        t = self.thresholds
        values["thresholds"] = {
            "overtaking": t.overtaking,
            "head_on": t.head_on,
            "crossing": t.crossing,
            "aft_sector": list(t.aft_sector),
        }
        return values
