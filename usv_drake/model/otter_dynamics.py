"""The Maritime Robotics Otter USV in 3 DOF (surge, sway, yaw), reduced from Fossen's 6-DOF model.

Pure NumPy, vectorised over leading axes: a state has shape ``(..., 8)``, so one vessel
(``(8,)``) and a whole fleet (``(N, 8)``) go through the same functions.

Source. Fossen's Otter (T. I. Fossen, *Handbook of Marine Craft Hydrodynamics and Motion
Control*, 2nd ed., Wiley 2021, and ``vehicles/otter.py`` of his Python Vehicle Simulator,
2025) is a 6-DOF model. It is reduced here the way it is built: the 6×6 rigid-body mass
matrix from the hull's and the payload's positions and Fossen's inertia dyadic, "best
practice" added mass, and from the 6-DOF matrices the rows and columns of surge, sway and
yaw. Heave, roll and pitch are left out as degrees of freedom; their steady effect on the
horizontal plane is kept as a quasi-static attitude: the hull trims and heels at once to
the 6-DOF model's equilibrium (see :func:`trim_angle` and :func:`heel_angle`), and the
payload's weight, which Fossen lets act in the body frame, then has a component in surge
and sway (:func:`payload_load`).

Frames. The world frame is the project's: ``x, y`` with the heading ``ψ`` measured
counter-clockwise from ``+x`` (z up). The body frame has ``x`` forward and ``y`` to port.
Fossen writes the model in NED with ``y`` to starboard. Mirroring ``y`` (``v → −v``,
``r → −r``) maps every term of the 3-DOF equations onto itself, except the propellers' yaw
moment, whose sign flips (the right propeller turns the bow to port, which here is a
positive yaw moment). Positions of the hull's centre of gravity and the payload are given
as Fossen gives them (x forward, z down); their ``y`` is 0, so the mirror leaves them alone.

The state is ``[x, y, ψ, u, v, r, n₁, n₂]``: world position and heading, body velocities
over ground (surge, sway, yaw rate) and the left and right propeller shaft speeds (rad/s).

The equations of motion are written in the velocity relative to the water,
``ν_r = ν − ν_c`` with ``ν_c`` the current in the body frame (Fossen 2021, on currents;
it holds for an irrotational current, constant over the integration step)::

    M ν̇_r + C(ν_r) ν_r + D ν_r + d(ν_r) = τ_propellers + τ_payload(u_r, r) + τ_wind
    ν̇ = ν̇_r + [r v_c, −r u_c, 0]          (the current seen from a turning hull)
    η̇ = [R(ψ) (u, v), r]
    ṅ_i = (sat(n_i,cmd) − n_i) / T_n        (first-order propeller lag)

with ``M = M_RB + M_A`` (3×3), ``C(ν) = C_RB(ν) + C_A(ν)`` the Coriolis-centripetal matrix of
the reduced matrices (the added mass's Munk moment in yaw included, as in Fossen's current
model), ``D = diag(−X_u, −Y_v, −N_r)`` plus the quadratic yaw damping, and ``d`` the
cross-flow drag by strip theory.
"""

import math
from dataclasses import dataclass, field

import numpy as np

from usv_drake.model import ieee_math
from usv_drake.model.small_matrices import inverse3, matrix_product

#: Acceleration of gravity (m/s²).
GRAVITY = 9.81
#: One knot (m/s).
KNOT = 0.5144
#: Index of each quantity in an Otter state vector.
X, Y, PSI, SURGE, SWAY, YAW_RATE, N_LEFT, N_RIGHT = range(8)
#: Size of an Otter state vector.
OTTER_STATE_SIZE = 8

#: Hoerner's 2-D cross-flow drag coefficient of a ship section against ``B / 2T``, as
#: digitised in Fossen (2021, on cross-flow drag) from S. F. Hoerner, *Fluid-Dynamic Drag*,
#: 1965. Between points it is interpolated linearly, beyond them held at the end value.
HOERNER_CURVE = np.array(
    [
        (0.0109, 1.9661),
        (0.1766, 1.9657),
        (0.3530, 1.8976),
        (0.4519, 1.7872),
        (0.4728, 1.5837),
        (0.4929, 1.2786),
        (0.4933, 1.2108),
        (0.5585, 1.0836),
        (0.6464, 0.9986),
        (0.8336, 0.8796),
        (0.9880, 0.8284),
        (1.3081, 0.7599),
        (1.6392, 0.6914),
        (1.8600, 0.6571),
        (2.3129, 0.6307),
        (2.6000, 0.5962),
        (3.0088, 0.5868),
        (3.4508, 0.5859),
        (3.7379, 0.5599),
        (4.0031, 0.5593),
    ]
)

# Newton steps of the trim equation from its small-angle solution: one step is within
# 1e-7 rad of the root over the whole speed range, two within 2e-15.
_TRIM_NEWTON_STEPS = 2
# The least share of the static pitch stiffness the speed terms of the trim may leave.
_TRIM_STIFFNESS_FLOOR = 0.25
#: The largest trim (rad) at full speed that the model accepts with the quasi-static trim
#: on: Fossen's restoring is linear in the pitch angle, and with a heavier payload its
#: weight pushes the trimmed hull ahead by tens of per cent (44 kg: +18 % top speed).
MAX_TRIM = 0.1


@dataclass(frozen=True)
class OtterParams:
    """Physical parameters of the Otter, with Fossen's published values as defaults.

    Unless said otherwise a value is that of Fossen's ``vehicles/otter.py`` (Python Vehicle
    Simulator, 2025), which documents the Maritime Robotics Otter in his handbook (2021).

    Attributes:
        hull_mass: ``m``, the hull (kg).
        payload_mass: ``m_p`` (kg).
        hull_cg: The hull's centre of gravity ``r_g`` (m), Fossen's body axes (x forward,
            z down): 0.2 m forward of the origin, 0.2 m above it.
        payload_position: ``r_p`` (m), same axes: 0.05 m forward, 0.35 m above the origin.
        length: ``L``, length overall (m).
        beam: ``B``, beam overall (m).
        gyration_ratios: Radii of gyration of the hull ``(R₄₄, R₅₅, R₆₆)`` as fractions of
            ``(B, L, L)``: 0.4 B, 0.25 L, 0.25 L.
        added_mass_ratios: Fossen's "best practice" added mass ``(−X_u̇, −Y_v̇, −Z_ẇ, −N_ṙ)``
            as fractions of the hull mass (the first three) and of the inertia dyadic's yaw
            entry (the last): 0.1 m, 1.5 m, 1.0 m, 1.7 I_z.
        pontoon_beam: ``B_pont``, beam of one pontoon (m).
        pontoon_offset: ``y_pont``, from the centre line to each pontoon's waterline centroid
            and propeller (m): the propellers' lever arm.
        block_coefficient: ``C_B`` of a pontoon; with the displacement it sets the draft.
        waterplane_coefficient: ``C_W`` of a pontoon's waterplane area.
        flotation_centre_x: ``LCF``, the centre of flotation's longitudinal position (m).
        water_density: ``ρ`` (kg/m³).
        crossflow_water_density: ``ρ`` in the cross-flow drag; Fossen's strip-theory routine
            (``gnc.crossFlowDrag``) has its own 1026.
        max_speed_knots: ``U_max`` (kn): sets the linear surge damping
            ``X_u = 24.4·g / U_max`` (full bollard pull at U_max, trim aside).
        sway_time_constant: ``T_sway`` (s): ``Y_v = M₂₂ / T_sway``.
        yaw_time_constant: ``T_yaw`` (s): ``N_r = M₆₆ / T_yaw``.
        yaw_quadratic_factor: Quadratic yaw damping ``factor · N_r · |r| r``.
        heave_damping_ratio: ``ζ₃``: heave damping ``Z_w = 2 ζ₃ ω₃ M₃₃`` (enters the trim).
        crossflow_drag_coefficient: 2-D cross-flow drag coefficient of a pontoon section;
            ``None``: Hoerner's curve at ``B_pont / 2T`` (1.004 for the defaults), as Fossen.
        crossflow_strips: ``n``: the cross-flow integral is Fossen's sum over ``n + 1``
            stations from stern to bow, both ends included, each weighted ``L / n``.
        thrust_coefficient_forward: ``k₊`` of one propeller (N·s²/rad²), thrust ``k₊ n²``.
        thrust_coefficient_reverse: ``k₋`` of one propeller in reverse.
        max_forward_thrust: Bollard pull of one propeller forward (N): sets ``n_max``.
        max_reverse_thrust: Bollard pull of one propeller in reverse (N): sets ``n_min``.
        propeller_time_constant: ``T_n`` (s) of the first-order propeller lag.
        quasi_static_attitude: Keep the payload's weight at the hull's quasi-static trim and
            heel (see :func:`payload_load`); off, the model is the bare 3-DOF reduction
            (full thrust then gives 3.086 m/s, not Fossen's 3.220 m/s).
        air_density: ``ρ_air`` (kg/m³); not in Fossen's model (it has no air load).
        frontal_wind_area: Projected frontal area above water (m²), an estimate.
        lateral_wind_area: Projected lateral area above water (m²), an estimate.
        wind_coefficients: ``(c_x, c_y, c_n)`` of the wind load: at the low end of the ranges
            given for ships (0.5-0.9, 0.7-0.95, 0.05-0.2; Fossen 2021).
    """

    hull_mass: float = 55.0
    payload_mass: float = 25.0
    hull_cg: tuple[float, float, float] = (0.2, 0.0, -0.2)
    payload_position: tuple[float, float, float] = (0.05, 0.0, -0.35)
    length: float = 2.0
    beam: float = 1.08
    gyration_ratios: tuple[float, float, float] = (0.4, 0.25, 0.25)
    added_mass_ratios: tuple[float, float, float, float] = (0.1, 1.5, 1.0, 1.7)
    pontoon_beam: float = 0.25
    pontoon_offset: float = 0.395
    block_coefficient: float = 0.4
    waterplane_coefficient: float = 0.75
    flotation_centre_x: float = -0.2
    water_density: float = 1025.0
    crossflow_water_density: float = 1026.0
    max_speed_knots: float = 6.0
    sway_time_constant: float = 1.0
    yaw_time_constant: float = 1.0
    yaw_quadratic_factor: float = 10.0
    heave_damping_ratio: float = 0.3
    crossflow_drag_coefficient: float | None = None
    crossflow_strips: int = 20
    thrust_coefficient_forward: float = 0.02216 / 2
    thrust_coefficient_reverse: float = 0.01289 / 2
    max_forward_thrust: float = 0.5 * 24.4 * GRAVITY
    max_reverse_thrust: float = 0.5 * 13.6 * GRAVITY
    propeller_time_constant: float = 0.1
    quasi_static_attitude: bool = True
    air_density: float = 1.226
    frontal_wind_area: float = 0.4
    lateral_wind_area: float = 0.7
    wind_coefficients: tuple[float, float, float] = (0.5, 0.7, 0.05)


@dataclass(frozen=True)
class OtterModel:
    """The coefficients of the 3-DOF equations, derived once from :class:`OtterParams`.

    Build it with :func:`otter_model`. Damping coefficients are positive numbers (the
    forces are their negatives times the velocities).

    Attributes:
        params: What it was derived from.
        mass: Total mass ``m + m_p`` (kg).
        cg: Centre of gravity of hull and payload together (m, Fossen's body axes).
        inertia: Fossen's inertia dyadic ``I_g`` (3×3, kg·m²).
        rigid_body_mass_matrix: ``M_RB`` (3×3) in ``(u, v, r)``, about the origin.
        added_mass_matrix: ``M_A = diag(−X_u̇, −Y_v̇, −N_ṙ)``.
        mass_matrix: ``M = M_RB + M_A``.
        inverse_mass_matrix: ``M⁻¹``.
        surge_damping: ``−X_u`` (N·s/m).
        sway_damping: ``−Y_v`` (N·s/m).
        yaw_damping: ``−N_r`` (N·m·s).
        draft: ``T`` (m).
        crossflow_coefficient: The 2-D cross-flow drag coefficient used.
        strip_positions: Longitudinal stations of the cross-flow sum (m).
        strip_width: Weight ``L / n`` of each station (m).
        payload_weight: ``W_p = m_p g`` (N).
        pitch_stiffness: ``G₅₅ = ρ g ∇ GM_L`` (N·m/rad).
        roll_stiffness: ``G₄₄ = ρ g ∇ GM_T`` (N·m/rad).
        heave_damping: ``−Z_w`` (N·s/m).
        heave_added_mass: ``−Z_ẇ`` (kg).
        n_max: Largest propeller speed (rad/s).
        n_min: Smallest (most negative) propeller speed (rad/s).
    """

    params: OtterParams
    mass: float
    cg: tuple[float, float, float]
    inertia: np.ndarray = field(repr=False)
    rigid_body_mass_matrix: np.ndarray = field(repr=False)
    added_mass_matrix: np.ndarray = field(repr=False)
    mass_matrix: np.ndarray = field(repr=False)
    inverse_mass_matrix: np.ndarray = field(repr=False)
    surge_damping: float
    sway_damping: float
    yaw_damping: float
    draft: float
    crossflow_coefficient: float
    strip_positions: np.ndarray = field(repr=False)
    strip_width: float
    payload_weight: float
    pitch_stiffness: float
    roll_stiffness: float
    heave_damping: float
    heave_added_mass: float
    n_max: float
    n_min: float

    @property
    def max_speed(self) -> float:
        """The steady surge speed at full thrust in still water (m/s), trim included."""
        return float(steady_surge_speed(2.0 * self.params.max_forward_thrust, self))


def skew(vector) -> np.ndarray:
    """The cross-product matrix ``S(a)``, with ``S(a) b = a × b``."""
    a1, a2, a3 = vector
    return np.array([[0.0, -a3, a2], [a3, 0.0, -a1], [-a2, a1, 0.0]])


def _rigid_body_mass_matrix_6dof(mass: float, cg: np.ndarray, inertia: np.ndarray) -> np.ndarray:
    """``M_RB = Hᵀ(r_g) diag(m I₃, I_g) H(r_g)`` about the origin (Fossen 2021, ch. 3)."""
    transform = np.eye(6)
    transform[:3, 3:] = skew(cg).T
    at_cg = np.zeros((6, 6))
    at_cg[:3, :3] = mass * np.eye(3)
    at_cg[3:, 3:] = inertia
    return matrix_product(matrix_product(transform.T, at_cg), transform)


def otter_model(params: OtterParams | None = None) -> OtterModel:
    """Derives the coefficients of the 3-DOF Otter equations.

    Args:
        params: Physical parameters; Fossen's published values when ``None``.

    Returns:
        The model.

    Raises:
        ValueError: When a parameter makes the model meaningless (non-positive mass,
            length, time constant or thrust, or a hull that does not float upright).
    """
    p = OtterParams() if params is None else params
    for name in (
        "hull_mass",
        "length",
        "beam",
        "pontoon_beam",
        "pontoon_offset",
        "block_coefficient",
        "waterplane_coefficient",
        "water_density",
        "crossflow_water_density",
        "max_speed_knots",
        "sway_time_constant",
        "yaw_time_constant",
        "thrust_coefficient_forward",
        "thrust_coefficient_reverse",
        "max_forward_thrust",
        "max_reverse_thrust",
        "propeller_time_constant",
    ):
        value = getattr(p, name)
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"Otter parameter {name} must be positive, got {value}")
    if not p.payload_mass >= 0:
        raise ValueError(f"Otter parameter payload_mass must be ≥ 0, got {p.payload_mass}")
    if p.crossflow_strips < 1:
        raise ValueError(f"Otter parameter crossflow_strips must be ≥ 1, got {p.crossflow_strips}")
    hull, payload = p.hull_mass, p.payload_mass
    mass = hull + payload
    hull_cg, r_p = np.array(p.hull_cg, dtype=float), np.array(p.payload_position, dtype=float)
    cg = (hull * hull_cg + payload * r_p) / mass
    # Fossen's inertia dyadic: the hull's radii of gyration, moved by the combined CG for
    # the hull and by its own position for the payload.
    radii = np.array(p.gyration_ratios) * np.array([p.beam, p.length, p.length])
    inertia = (
        hull * np.diag(radii * radii)
        - hull * matrix_product(skew(cg), skew(cg))
        - payload * matrix_product(skew(r_p), skew(r_p))
    )
    rigid_6 = _rigid_body_mass_matrix_6dof(mass, cg, inertia)
    a_u, a_v, a_w, a_r = p.added_mass_ratios
    horizontal = np.ix_([0, 1, 5], [0, 1, 5])
    rigid = rigid_6[horizontal]
    added = np.diag([a_u * hull, a_v * hull, a_r * inertia[2, 2]])
    mass_matrix = rigid + added
    # X_u is chosen so that the two propellers' full forward thrust balances it at U_max:
    # 24.4·g / U_max ≈ 77.55 N·s/m for the defaults.
    surge_damping = 2.0 * p.max_forward_thrust / (p.max_speed_knots * KNOT)

    # Hydrostatics of the two pontoons (Fossen 2021, ch. 4), for the trim and the heel.
    displaced_volume = mass / p.water_density
    draft = displaced_volume / (2.0 * p.block_coefficient * p.pontoon_beam * p.length)
    cw = p.waterplane_coefficient
    waterplane_area = 2.0 * cw * p.length * p.pontoon_beam
    longitudinal_moment = 0.8 * 2.0 * p.pontoon_beam * (p.length * p.length * p.length) / 12.0
    transverse_moment = 2.0 / 12.0 * p.length * (
        p.pontoon_beam * p.pontoon_beam * p.pontoon_beam
    ) * 6.0 * (cw * cw * cw) / ((1.0 + cw) * (1.0 + 2.0 * cw)) + waterplane_area * (
        p.pontoon_offset * p.pontoon_offset
    )
    keel_to_buoyancy = (2.5 * draft - 0.5 * displaced_volume / (p.length * p.pontoon_beam)) / 3.0
    keel_to_gravity = draft - cg[2]
    metacentric_height = keel_to_buoyancy + longitudinal_moment / displaced_volume - keel_to_gravity
    transverse_height = keel_to_buoyancy + transverse_moment / displaced_volume - keel_to_gravity
    pitch_stiffness = p.water_density * GRAVITY * displaced_volume * metacentric_height
    roll_stiffness = p.water_density * GRAVITY * displaced_volume * transverse_height
    heave_added_mass = a_w * hull
    heave_stiffness = p.water_density * GRAVITY * waterplane_area
    heave_mass = rigid_6[2, 2] + heave_added_mass
    heave_damping = (
        2.0 * p.heave_damping_ratio * math.sqrt(heave_stiffness / heave_mass) * heave_mass
    )
    for axis, height in (("longitudinal", metacentric_height), ("transverse", transverse_height)):
        if not height > 0:
            raise ValueError(
                f"a payload of {payload:g} kg leaves a {axis} metacentric height of "
                f"{height:.3f} m: the hull would not float upright (GM must be > 0)"
            )

    coefficient = p.crossflow_drag_coefficient
    if coefficient is None:
        curve = HOERNER_CURVE
        coefficient = float(np.interp(p.pontoon_beam / (2.0 * draft), curve[:, 0], curve[:, 1]))
    strip_width = p.length / p.crossflow_strips
    strip_positions = -p.length / 2 + strip_width * np.arange(p.crossflow_strips + 1)
    model = OtterModel(
        params=p,
        mass=mass,
        cg=tuple(float(c) for c in cg),
        inertia=inertia,
        rigid_body_mass_matrix=rigid,
        added_mass_matrix=added,
        mass_matrix=mass_matrix,
        inverse_mass_matrix=inverse3(mass_matrix),
        surge_damping=surge_damping,
        sway_damping=mass_matrix[1, 1] / p.sway_time_constant,
        yaw_damping=mass_matrix[2, 2] / p.yaw_time_constant,
        draft=draft,
        crossflow_coefficient=coefficient,
        strip_positions=strip_positions,
        strip_width=strip_width,
        payload_weight=payload * GRAVITY,
        pitch_stiffness=pitch_stiffness,
        roll_stiffness=roll_stiffness,
        heave_damping=heave_damping,
        heave_added_mass=heave_added_mass,
        n_max=math.sqrt(p.max_forward_thrust / p.thrust_coefficient_forward),
        n_min=-math.sqrt(p.max_reverse_thrust / p.thrust_coefficient_reverse),
    )
    if p.quasi_static_attitude and payload > 0:
        trim = float(trim_angle(np.array(model.max_speed), model))
        if not abs(trim) <= MAX_TRIM:
            raise ValueError(
                f"a payload of {payload:g} kg trims the hull by {abs(trim):.3f} rad at full "
                f"speed, beyond the {MAX_TRIM} rad of Fossen's linear hydrostatics (and its "
                "weight would push the hull ahead): keep it under about 44 kg, or turn "
                "quasi_static_attitude off"
            )
    return model


def trim_angle(relative_surge: np.ndarray, model: OtterModel) -> np.ndarray:
    """The pitch ``θ`` (rad, NED: bow up positive) at which Fossen's 6-DOF Otter runs straight.

    Fossen's model lets the payload's weight act in the body frame and restores the hull
    linearly about its unloaded equilibrium. In steady straight running (``p = q = v =
    r = 0``, constant depth so ``w = u tan θ``) its heave and pitch rows reduce to one
    equation in ``θ``::

        W_p (LCF − x_p) cos θ − W_p z_p sin θ − G₅₅ θ + ((a_w − a_u) u² − LCF·Z_w u) tan θ = 0

    (payload moment about the centre of flotation, pitch restoring, the added mass's Munk
    moment and the heave damping's moment). It is solved by Newton's method from its
    small-angle solution. Heave and pitch settle within a second (their natural
    frequencies are several rad/s), so the manoeuvring model carries this equilibrium as a
    quasi-static trim; what a turn adds to it (of order ``m z_g r v``) is left out.

    The speed terms are capped where they would leave less than a quarter of the static
    pitch stiffness (at 4.9 m/s through the water for the defaults; the Otter tops out at
    3.2 m/s), so the trim is held there: from about 5.8 m/s Fossen's 6-DOF model has no
    pitch equilibrium at all (its Munk moment overcomes the restoring).

    Args:
        relative_surge: ``u_r`` (m/s), any shape.
        model: The Otter model.

    Returns:
        ``θ``, same shape; negative is bow down.
    """
    p = model.params
    lever = p.flotation_centre_x - p.payload_position[0]
    z_p = p.payload_position[2]
    w = model.payload_weight
    static = model.pitch_stiffness + w * z_p  # the stiffness at rest, small angles
    munk = model.heave_added_mass - p.added_mass_ratios[0] * p.hull_mass
    damping = -p.flotation_centre_x * model.heave_damping
    u = relative_surge
    speed_term = np.minimum(munk * u * u + damping * u, (1.0 - _TRIM_STIFFNESS_FLOOR) * static)
    theta = w * lever / (static - speed_term)
    for _ in range(_TRIM_NEWTON_STEPS):
        c, s = ieee_math.cos_array(theta), ieee_math.sin_array(theta)
        f = w * lever * c - w * z_p * s - model.pitch_stiffness * theta + speed_term * s / c
        slope = -w * lever * s - w * z_p * c - model.pitch_stiffness + speed_term / (c * c)
        theta = theta - f / slope
    return theta


def heel_angle(relative_surge: np.ndarray, yaw_rate: np.ndarray, model: OtterModel) -> np.ndarray:
    """The roll ``φ`` (rad, starboard side down positive, in either frame) of a steady turn.

    The roll row of Fossen's 6-DOF model in a steady turn (``p = q = 0``): the rigid-body
    Coriolis moment of a CG above the waterline, ``m z_g r u``, against the restoring
    ``G₄₄ φ`` less the payload's heeling moment ``−z_p W_p φ`` (small angles)::

        φ = m z_g r_NED u / (G₄₄ + z_p W_p)

    The hull heels outward; with ``r = −r_NED`` in the project's frame. What the trim
    and the heave and roll rates add (a few per cent of it) is left out.

    Args:
        relative_surge: ``u_r`` (m/s), any shape.
        yaw_rate: ``r`` (rad/s, counter-clockwise), same shape.
        model: The Otter model.

    Returns:
        ``φ``, same shape.
    """
    z_g, z_p = model.cg[2], model.params.payload_position[2]
    stiffness = model.roll_stiffness + z_p * model.payload_weight
    return -model.mass * z_g * yaw_rate * relative_surge / stiffness


def payload_load(relative_surge: np.ndarray, yaw_rate: np.ndarray, model: OtterModel):
    """The payload's weight in the body frame at the quasi-static trim and heel.

    Fossen's model lets the payload's weight ``W_p`` act along the body axes as the hull
    trims by ``θ`` and heels by ``φ`` (its buoyancy and the hull's weight stay in the linear
    restoring, which has no horizontal component). In the project's body frame that is
    ``X = −W_p sin θ`` (ahead when the bow is down), ``Y = −W_p sin φ cos θ`` (toward the
    low side) and ``N = x_p Y``. Zero when :attr:`OtterParams.quasi_static_attitude` is off.

    Args:
        relative_surge: ``u_r`` (m/s), any shape.
        yaw_rate: ``r`` (rad/s), same shape.
        model: The Otter model.

    Returns:
        ``(X, Y, N)``: three arrays of that shape (N, N, N·m).
    """
    shape = np.broadcast_shapes(np.shape(relative_surge), np.shape(yaw_rate))
    if not model.params.quasi_static_attitude or model.payload_weight == 0.0:
        zero = np.zeros(shape)
        return zero, zero, zero
    trim = trim_angle(relative_surge, model)
    heel = heel_angle(relative_surge, yaw_rate, model)
    surge = -model.payload_weight * ieee_math.sin_array(trim)
    sway = -model.payload_weight * ieee_math.sin_array(heel) * ieee_math.cos_array(trim)
    return surge, sway, model.params.payload_position[0] * sway


def trim_force(relative_surge: np.ndarray, model: OtterModel) -> np.ndarray:
    """The surge force of the payload at the trim, ``−W_p sin θ(u_r)`` (N).

    Args:
        relative_surge: ``u_r`` (m/s), any shape.
        model: The Otter model.

    Returns:
        The force, same shape; zero with the quasi-static attitude off.
    """
    return payload_load(relative_surge, np.zeros(np.shape(relative_surge)), model)[0]


def surge_resistance(relative_surge: np.ndarray, model: OtterModel) -> np.ndarray:
    """The thrust (N) that holds a steady straight surge speed: ``X_u u_r − trim force``.

    Args:
        relative_surge: ``u_r`` (m/s), any shape.
        model: The Otter model.

    Returns:
        The thrust, same shape.
    """
    return model.surge_damping * relative_surge - trim_force(relative_surge, model)


def steady_surge_speed(thrust: np.ndarray, model: OtterModel) -> np.ndarray:
    """The straight-line speed through the water (m/s) that a total thrust holds.

    Solves ``surge_resistance(u) = thrust`` by fixed-point iteration on
    ``u = (thrust + trim force(u)) / X_u`` (a contraction: the trim force changes by
    a few newtons over the Otter's whole speed range).

    Args:
        thrust: Total thrust of both propellers (N), any shape.
        model: The Otter model.

    Returns:
        The speed, same shape.
    """
    thrust = np.asarray(thrust, dtype=float)
    speed = thrust / model.surge_damping
    for _ in range(60):
        speed = (thrust + trim_force(speed, model)) / model.surge_damping
    return speed


def propeller_thrust(speed: np.ndarray, model: OtterModel) -> np.ndarray:
    """Thrust ``k n|n|`` of propellers turning at ``speed`` (rad/s), saturated first.

    Args:
        speed: Shaft speeds, any shape.
        model: The Otter model (coefficients and speed limits).

    Returns:
        Thrusts (N), same shape; forward and reverse use their own coefficients.
    """
    n = np.minimum(np.maximum(speed, model.n_min), model.n_max)
    p = model.params
    coefficient = np.where(n > 0, p.thrust_coefficient_forward, p.thrust_coefficient_reverse)
    return coefficient * n * np.abs(n)


def propeller_speed_for_thrust(thrust: np.ndarray, model: OtterModel) -> np.ndarray:
    """The shaft speed (rad/s) that gives ``thrust`` (N): the inverse of the thrust law.

    Args:
        thrust: Wanted thrusts, any shape; clipped to what a propeller can give.
        model: The Otter model.

    Returns:
        Shaft speeds within ``[n_min, n_max]``, same shape.
    """
    p = model.params
    thrust = np.minimum(np.maximum(thrust, -p.max_reverse_thrust), p.max_forward_thrust)
    coefficient = np.where(thrust > 0, p.thrust_coefficient_forward, p.thrust_coefficient_reverse)
    return np.sign(thrust) * np.sqrt(np.abs(thrust) / coefficient)


def world_to_body(vector: np.ndarray, heading: np.ndarray) -> np.ndarray:
    """Expresses world-frame horizontal vectors in the body frame of a vessel.

    Args:
        vector: Shape ``(..., 2)``.
        heading: ``ψ`` (rad), shape ``(...)``.

    Returns:
        ``R(ψ)ᵀ vector``, shape ``(..., 2)``.
    """
    c, s = ieee_math.cos_array(heading), ieee_math.sin_array(heading)
    x, y = vector[..., 0], vector[..., 1]
    return np.stack([c * x + s * y, -s * x + c * y], axis=-1)


def body_to_world(vector: np.ndarray, heading: np.ndarray) -> np.ndarray:
    """Expresses body-frame horizontal vectors in the world frame.

    Args:
        vector: Shape ``(..., 2)``.
        heading: ``ψ`` (rad), shape ``(...)``.

    Returns:
        ``R(ψ) vector``, shape ``(..., 2)``.
    """
    c, s = ieee_math.cos_array(heading), ieee_math.sin_array(heading)
    x, y = vector[..., 0], vector[..., 1]
    return np.stack([c * x - s * y, s * x + c * y], axis=-1)


def wind_load(relative_wind: np.ndarray, model: OtterModel) -> np.ndarray:
    """Wind force and moment on the hull (Fossen 2021, on wind loads; constant coefficients).

    With ``q = ½ ρ_air V_rw²`` and ``a`` the direction in which the relative wind blows, in
    the body frame: ``X = c_x q A_F cos a``, ``Y = c_y q A_L sin a``,
    ``N = c_n q A_L L sin 2a``. A positive ``c_n`` turns the bow into the wind.

    Args:
        relative_wind: The air's velocity relative to the hull, in the body frame,
            shape ``(..., 2)`` (m/s).
        model: The Otter model.

    Returns:
        ``(X, Y, N)``, shape ``(..., 3)`` (N, N, N·m).
    """
    p = model.params
    c_x, c_y, c_n = p.wind_coefficients
    u, v = relative_wind[..., 0], relative_wind[..., 1]
    speed_squared = u * u + v * v
    q = 0.5 * p.air_density * speed_squared
    # cos a = u/V and sin a = v/V, written without atan2 so that no wind gives exactly zero.
    speed = np.sqrt(speed_squared)
    safe_speed = np.where(speed > 0, speed, 1.0)
    cos_a, sin_a = u / safe_speed, v / safe_speed
    load = np.empty(relative_wind.shape[:-1] + (3,))
    load[..., 0] = c_x * q * p.frontal_wind_area * cos_a
    load[..., 1] = c_y * q * p.lateral_wind_area * sin_a
    load[..., 2] = c_n * q * p.lateral_wind_area * p.length * 2.0 * sin_a * cos_a
    return load


def crossflow_drag(relative_sway: np.ndarray, yaw_rate: np.ndarray, model: OtterModel):
    """Cross-flow drag in sway and yaw by strip theory, summed as Fossen sums it.

    ``Y = −½ ρ T C_d Σ_k |v + x_k r| (v + x_k r) Δx`` and
    ``N = −½ ρ T C_d Σ_k x_k |v + x_k r| (v + x_k r) Δx`` over the stations ``x_k`` of
    :attr:`OtterModel.strip_positions`, each weighted ``Δx = L / n``.

    Args:
        relative_sway: ``v_r`` (m/s), shape ``(...)``.
        yaw_rate: ``r`` (rad/s), shape ``(...)``.
        model: The Otter model.

    Returns:
        ``(Y, N)``: two arrays of shape ``(...)``.
    """
    p = model.params
    x = model.strip_positions
    local = relative_sway[..., None] + x * yaw_rate[..., None]
    pressure = np.abs(local) * local
    scale = (
        -0.5 * p.crossflow_water_density * model.draft * model.crossflow_coefficient
    ) * model.strip_width
    return scale * pressure.sum(axis=-1), scale * (x * pressure).sum(axis=-1)


def coriolis_force(mass_matrix: np.ndarray, u: np.ndarray, v: np.ndarray, r: np.ndarray):
    """``−C(ν) ν`` of a 3-DOF mass matrix with ``M₁₂ = M₁₃ = 0`` (Fossen 2021, ch. 6).

    ``C(ν) = [[0, 0, −M₂₂v − M₂₃r], [0, 0, M₁₁u], [M₂₂v + M₂₃r, −M₁₁u, 0]]``: for
    ``M_RB`` the centripetal terms of a CG at ``x_g``, for ``M_A`` the added mass's
    Coriolis forces and Munk moment. It is linear in ``M``, so ``C_RB + C_A`` is ``C(M)``.

    Args:
        mass_matrix: ``M`` (3×3).
        u: Surge (m/s), shape ``(...)``.
        v: Sway (m/s), shape ``(...)``.
        r: Yaw rate (rad/s), shape ``(...)``.

    Returns:
        ``(X, Y, N)``: three arrays of shape ``(...)``.
    """
    sway_momentum = mass_matrix[1, 1] * v + mass_matrix[1, 2] * r
    surge_momentum = mass_matrix[0, 0] * u
    return sway_momentum * r, -surge_momentum * r, surge_momentum * v - sway_momentum * u


def otter_derivative(
    state: np.ndarray,
    propeller_command: np.ndarray,
    current: np.ndarray,
    wind: np.ndarray,
    model: OtterModel,
    external_load: np.ndarray | None = None,
) -> np.ndarray:
    """The time derivative of Otter states (the equations in the module docstring).

    Args:
        state: ``[x, y, ψ, u, v, r, n₁, n₂]``, shape ``(..., 8)``.
        propeller_command: Commanded shaft speeds ``(n₁, n₂)`` (rad/s), shape ``(..., 2)``;
            saturated to ``[n_min, n_max]``.
        current: Current velocity in the world frame (m/s), shape ``(..., 2)``.
        wind: Wind velocity in the world frame (m/s), shape ``(..., 2)``.
        model: The Otter model.
        external_load: A load ``[X, Y, N]`` in the body frame (N, N, N m) added to the
            right-hand side (the waves'), shape ``(..., 3)``; ``None`` adds nothing.

    Returns:
        The derivative, shape ``(..., 8)``.
    """
    p = model.params
    shape = np.broadcast_shapes(
        state.shape[:-1], propeller_command.shape[:-1], current.shape[:-1], wind.shape[:-1]
    )
    heading = state[..., PSI]
    cos_psi, sin_psi = ieee_math.cos_array(heading), ieee_math.sin_array(heading)
    u, v, r = state[..., SURGE], state[..., SWAY], state[..., YAW_RATE]
    # The current in the body frame, R(ψ)ᵀ V_c, and the velocity through the water.
    u_c = cos_psi * current[..., 0] + sin_psi * current[..., 1]
    v_c = -sin_psi * current[..., 0] + cos_psi * current[..., 1]
    u_r, v_r = u - u_c, v - v_c

    thrust = propeller_thrust(state[..., N_LEFT : N_RIGHT + 1], model)
    left, right = thrust[..., 0], thrust[..., 1]
    crossflow_y, crossflow_n = crossflow_drag(v_r, r, model)
    coriolis_x, coriolis_y, coriolis_n = coriolis_force(model.mass_matrix, u_r, v_r, r)
    payload_x, payload_y, payload_n = payload_load(u_r, r, model)
    force_x = left + right - model.surge_damping * u_r + coriolis_x + payload_x
    force_y = crossflow_y - model.sway_damping * v_r + coriolis_y + payload_y
    force_n = (
        p.pontoon_offset * (right - left)
        + crossflow_n
        - model.yaw_damping * (1.0 + p.yaw_quadratic_factor * np.abs(r)) * r
        + coriolis_n
        + payload_n
    )
    # The air load acts on the wind relative to the hull. In calm air (no wind at all) it
    # is left out, as Fossen's model has no air drag (about 0.1 % of the water drag).
    if np.any(wind):
        relative_wind = np.empty(shape + (2,))
        relative_wind[..., 0] = cos_psi * wind[..., 0] + sin_psi * wind[..., 1] - u
        relative_wind[..., 1] = -sin_psi * wind[..., 0] + cos_psi * wind[..., 1] - v
        load = wind_load(relative_wind, model)
        calm = (wind[..., 0] == 0.0) & (wind[..., 1] == 0.0)
        force_x = force_x + np.where(calm, 0.0, load[..., 0])
        force_y = force_y + np.where(calm, 0.0, load[..., 1])
        force_n = force_n + np.where(calm, 0.0, load[..., 2])
    if external_load is not None:
        force_x = force_x + external_load[..., 0]
        force_y = force_y + external_load[..., 1]
        force_n = force_n + external_load[..., 2]
    inverse = model.inverse_mass_matrix  # [[a, 0, 0], [0, b, c], [0, c, d]]

    derivative = np.empty(shape + (OTTER_STATE_SIZE,))
    derivative[..., X] = cos_psi * u - sin_psi * v
    derivative[..., Y] = sin_psi * u + cos_psi * v
    derivative[..., PSI] = r
    # ν̇ = ν̇_r + ν̇_c, and a constant world current seen from a hull turning at r changes
    # in the body frame by (r v_c, −r u_c).
    derivative[..., SURGE] = inverse[0, 0] * force_x + r * v_c
    derivative[..., SWAY] = inverse[1, 1] * force_y + inverse[1, 2] * force_n - r * u_c
    derivative[..., YAW_RATE] = inverse[2, 1] * force_y + inverse[2, 2] * force_n
    target = np.minimum(np.maximum(propeller_command, model.n_min), model.n_max)
    derivative[..., N_LEFT : N_RIGHT + 1] = (
        target - state[..., N_LEFT : N_RIGHT + 1]
    ) / p.propeller_time_constant
    return derivative


def otter_step(
    state: np.ndarray,
    propeller_command: np.ndarray,
    current: np.ndarray,
    wind: np.ndarray,
    model: OtterModel,
    time_step: float,
    substeps: int,
    external_load: np.ndarray | None = None,
) -> np.ndarray:
    """Advances Otter states by ``time_step`` with ``substeps`` fixed classical RK4 steps.

    The command, the current, the wind and an external load are held constant over the
    step (zero-order hold), as a discrete controller and a slowly varying environment
    deliver them. The heading is wrapped to ``(−π, π]`` at the end.

    Args:
        state: ``[x, y, ψ, u, v, r, n₁, n₂]``, shape ``(..., 8)``.
        propeller_command: ``(n₁, n₂)`` (rad/s), shape ``(..., 2)``.
        current: World-frame current (m/s), shape ``(..., 2)``.
        wind: World-frame wind (m/s), shape ``(..., 2)``.
        model: The Otter model.
        time_step: ``Δt`` (s).
        substeps: Number of RK4 steps inside ``Δt`` (≥ 1).
        external_load: A body-frame load ``[X, Y, N]`` held over the step (see
            :func:`otter_derivative`), shape ``(..., 3)``, or ``None``.

    Returns:
        The state after ``time_step``, shape ``(..., 8)``.
    """
    h = time_step / substeps
    x = np.asarray(state, dtype=float)
    inputs = (propeller_command, current, wind, model, external_load)
    for _ in range(substeps):
        k1 = otter_derivative(x, *inputs)
        k2 = otter_derivative(x + 0.5 * h * k1, *inputs)
        k3 = otter_derivative(x + 0.5 * h * k2, *inputs)
        k4 = otter_derivative(x + h * k3, *inputs)
        x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    x[..., PSI] = wrap_angle(x[..., PSI])
    return x


def wrap_angle(angle: np.ndarray) -> np.ndarray:
    """Wraps angles to ``(−π, π]``.

    Args:
        angle: Angles (rad), any shape.

    Returns:
        The same angles within ``(−π, π]``.
    """
    return np.pi - np.mod(np.pi - angle, 2.0 * np.pi)
