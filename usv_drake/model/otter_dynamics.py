"""The Maritime Robotics Otter USV in 3 DOF (surge, sway, yaw), after Fossen's model.

Pure NumPy, vectorised over leading axes: a state has shape ``(..., 8)``, so one vessel
(``(8,)``) and a whole fleet (``(N, 8)``) go through the same functions.

Frames. The world frame is the project's: ``x, y`` with the heading ``ψ`` measured
counter-clockwise from ``+x`` (z up). The body frame has ``x`` forward and ``y`` to port.
Fossen writes the model in NED with ``y`` to starboard; the 3-DOF equations have the same
form in both right-handed frames, only the sign of the propellers' yaw moment is mirrored
(the right propeller turns the bow to port, which here is a positive yaw moment).

The state is ``[x, y, ψ, u, v, r, n₁, n₂]``: world position and heading, body velocities
over ground (surge, sway, yaw rate) and the left and right propeller shaft speeds (rad/s).

The equations of motion are written in the velocity relative to the water,
``ν_r = ν − ν_c`` with ``ν_c`` the current in the body frame (Fossen 2021, on currents;
it holds for an irrotational current, constant over the integration step)::

    M ν̇_r + C_RB(ν_r) ν_r + C_A(ν_r) ν_r + D ν_r + d(ν_r) = τ_propellers + τ_wind
    ν̇ = ν̇_r + [r v_c, −r u_c, 0]          (the current seen from a turning hull)
    η̇ = [R(ψ) (u, v), r]
    ṅ_i = (sat(n_i,cmd) − n_i) / T_n        (first-order propeller lag)

Parameters are those of Fossen's Python Vehicle Simulator (``vehicles/otter.py``, 2021+):
length 2.0 m, beam 1.08 m, hull 55 kg plus a 25 kg payload, added mass by "best practice"
ratios, linear surge damping ``X_u = 24.4·g/U_max`` with ``U_max = 6 kn`` (so full thrust
gives 6 kn), yaw damping from a 1 s yaw time constant plus a quadratic term, cross-flow drag
by strip theory and bollard-pull propeller coefficients. The 3-DOF model keeps the
horizontal-plane rows and columns of the 6-DOF model (heave, roll and pitch are zero).
"""

import math
from dataclasses import dataclass, field

import numpy as np

#: Acceleration of gravity (m/s²).
GRAVITY = 9.81
#: One knot (m/s).
KNOT = 0.5144
#: Index of each quantity in an Otter state vector.
X, Y, PSI, SURGE, SWAY, YAW_RATE, N_LEFT, N_RIGHT = range(8)
#: Size of an Otter state vector.
OTTER_STATE_SIZE = 8


@dataclass(frozen=True)
class OtterParams:
    """Physical parameters of the Otter, with Fossen's published values as defaults.

    Attributes:
        hull_mass: Mass of the hull (kg).
        payload_mass: Payload (kg), carried at the origin in the horizontal plane.
        length: Length overall (m).
        beam: Beam overall (m).
        pontoon_beam: Beam of one pontoon (m).
        pontoon_offset: Distance from the centre line to each pontoon and propeller (m).
        hull_cg_x: Longitudinal position of the hull's centre of gravity (m, forward of the
            origin).
        block_coefficient: Block coefficient of a pontoon (sets the draft).
        water_density: ``ρ`` (kg/m³).
        max_speed_knots: ``U_max``: the surge speed reached at full thrust (kn); it sets the
            linear surge damping ``X_u = 24.4·g / U_max``.
        yaw_time_constant: ``T_yaw`` (s): sets the linear yaw damping ``N_r = M₃₃ / T_yaw``.
        yaw_quadratic_factor: Quadratic yaw damping ``factor · N_r · |r| r``.
        crossflow_drag_coefficient: 2-D cross-flow drag coefficient of a pontoon section
            (Hoerner's curve at ``B_pont / 2T = 0.64`` gives 1.004).
        thrust_coefficient_forward: ``k₊`` of one propeller (N·s²/rad²), thrust ``k₊ n²``.
        thrust_coefficient_reverse: ``k₋`` of one propeller in reverse.
        max_forward_thrust: Bollard pull of one propeller forward (N): sets ``n_max``.
        max_reverse_thrust: Bollard pull of one propeller in reverse (N): sets ``n_min``.
        propeller_time_constant: ``T_n`` (s) of the first-order propeller lag.
        air_density: ``ρ_air`` (kg/m³).
        frontal_wind_area: Projected frontal area above water (m²), an estimate.
        lateral_wind_area: Projected lateral area above water (m²), an estimate.
        wind_coefficients: ``(c_x, c_y, c_n)`` of the wind load: at the low end of the ranges
            given for ships (0.5-0.9, 0.7-0.95, 0.05-0.2; Fossen 2021).
    """

    hull_mass: float = 55.0
    payload_mass: float = 25.0
    length: float = 2.0
    beam: float = 1.08
    pontoon_beam: float = 0.25
    pontoon_offset: float = 0.395
    hull_cg_x: float = 0.2
    block_coefficient: float = 0.4
    water_density: float = 1025.0
    max_speed_knots: float = 6.0
    yaw_time_constant: float = 1.0
    yaw_quadratic_factor: float = 10.0
    crossflow_drag_coefficient: float = 1.004
    thrust_coefficient_forward: float = 0.02216 / 2
    thrust_coefficient_reverse: float = 0.01289 / 2
    max_forward_thrust: float = 0.5 * 24.4 * GRAVITY
    max_reverse_thrust: float = 0.5 * 13.6 * GRAVITY
    propeller_time_constant: float = 1.0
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
        mass: Total mass ``m`` (kg).
        cg_x: ``x_g`` of hull and payload together (m).
        mass_matrix: ``M = M_RB + M_A`` (3×3) in ``(u, v, r)``.
        inverse_mass_matrix: ``M⁻¹``.
        added_mass: ``(−X_u̇, −Y_v̇, −N_ṙ)``.
        surge_damping: ``−X_u`` (N·s/m).
        yaw_damping: ``−N_r`` (N·m·s).
        draft: ``T`` (m).
        strip_positions: Longitudinal centres of the cross-flow strips (m).
        strip_width: Width of each strip (m).
        n_max: Largest propeller speed (rad/s).
        n_min: Smallest (most negative) propeller speed (rad/s).
    """

    params: OtterParams
    mass: float
    cg_x: float
    mass_matrix: np.ndarray = field(repr=False)
    inverse_mass_matrix: np.ndarray = field(repr=False)
    added_mass: tuple[float, float, float]
    surge_damping: float
    yaw_damping: float
    draft: float
    strip_positions: np.ndarray = field(repr=False)
    strip_width: float
    n_max: float
    n_min: float

    @property
    def max_speed(self) -> float:
        """``U_max`` (m/s): the steady surge speed at full thrust in still water."""
        return 2.0 * self.params.max_forward_thrust / self.surge_damping


def otter_model(params: OtterParams | None = None, strips: int = 20) -> OtterModel:
    """Derives the coefficients of the 3-DOF Otter equations.

    Args:
        params: Physical parameters; Fossen's published values when ``None``.
        strips: Number of strips of the cross-flow drag integral (midpoint rule).

    Returns:
        The model.

    Raises:
        ValueError: When a parameter makes the model meaningless (non-positive mass,
            length, time constant or thrust).
    """
    p = OtterParams() if params is None else params
    for name in (
        "hull_mass",
        "length",
        "beam",
        "pontoon_beam",
        "pontoon_offset",
        "block_coefficient",
        "water_density",
        "max_speed_knots",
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
    mass = p.hull_mass + p.payload_mass
    # The payload sits at the origin in the horizontal plane, so it moves the CG aft.
    cg_x = p.hull_mass * p.hull_cg_x / mass
    # Yaw inertia about the origin, built as Fossen's otter.py builds it: the hull's radius
    # of gyration 0.25 L about the combined CG, then moved to the origin (16.30 kg·m² for
    # the default 55 + 25 kg).
    yaw_inertia_cg = p.hull_mass * (0.25 * p.length) ** 2 + p.hull_mass * cg_x**2
    yaw_inertia = yaw_inertia_cg + mass * cg_x**2
    # Added mass by Fossen's "best practice" ratios of the hull's mass and yaw inertia.
    added_mass = (0.1 * p.hull_mass, 1.5 * p.hull_mass, 1.7 * yaw_inertia_cg)
    mass_matrix = np.array(
        [
            [mass + added_mass[0], 0.0, 0.0],
            [0.0, mass + added_mass[1], mass * cg_x],
            [0.0, mass * cg_x, yaw_inertia + added_mass[2]],
        ]
    )
    max_speed = p.max_speed_knots * KNOT
    # X_u is chosen so that the two propellers' full forward thrust balances it at U_max:
    # 24.4·g / U_max ≈ 77.55 N·s/m for the defaults.
    surge_damping = 2.0 * p.max_forward_thrust / max_speed
    yaw_damping = mass_matrix[2, 2] / p.yaw_time_constant
    displaced_volume = mass / p.water_density
    draft = displaced_volume / (2.0 * p.block_coefficient * p.pontoon_beam * p.length)
    strip_width = p.length / strips
    strip_positions = -p.length / 2 + strip_width * (np.arange(strips) + 0.5)
    return OtterModel(
        params=p,
        mass=mass,
        cg_x=cg_x,
        mass_matrix=mass_matrix,
        inverse_mass_matrix=np.linalg.inv(mass_matrix),
        added_mass=added_mass,
        surge_damping=surge_damping,
        yaw_damping=yaw_damping,
        draft=draft,
        strip_positions=strip_positions,
        strip_width=strip_width,
        n_max=math.sqrt(p.max_forward_thrust / p.thrust_coefficient_forward),
        n_min=-math.sqrt(p.max_reverse_thrust / p.thrust_coefficient_reverse),
    )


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
    c, s = np.cos(heading), np.sin(heading)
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
    c, s = np.cos(heading), np.sin(heading)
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
    """Cross-flow drag in sway and yaw by strip theory.

    ``Y = −½ ρ T C_d ∫ |v + x r| (v + x r) dx`` and ``N = −½ ρ T C_d ∫ x |v + x r| (v + x r) dx``
    over the length, by the midpoint rule.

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
    scale = -0.5 * p.water_density * model.draft * p.crossflow_drag_coefficient * model.strip_width
    return scale * pressure.sum(axis=-1), scale * (x * pressure).sum(axis=-1)


def otter_derivative(
    state: np.ndarray,
    propeller_command: np.ndarray,
    current: np.ndarray,
    wind: np.ndarray,
    model: OtterModel,
) -> np.ndarray:
    """The time derivative of Otter states (the equations in the module docstring).

    Args:
        state: ``[x, y, ψ, u, v, r, n₁, n₂]``, shape ``(..., 8)``.
        propeller_command: Commanded shaft speeds ``(n₁, n₂)`` (rad/s), shape ``(..., 2)``;
            saturated to ``[n_min, n_max]``.
        current: Current velocity in the world frame (m/s), shape ``(..., 2)``.
        wind: Wind velocity in the world frame (m/s), shape ``(..., 2)``.
        model: The Otter model.

    Returns:
        The derivative, shape ``(..., 8)``.
    """
    p = model.params
    shape = np.broadcast_shapes(
        state.shape[:-1], propeller_command.shape[:-1], current.shape[:-1], wind.shape[:-1]
    )
    heading = state[..., PSI]
    cos_psi, sin_psi = np.cos(heading), np.sin(heading)
    u, v, r = state[..., SURGE], state[..., SWAY], state[..., YAW_RATE]
    # The current in the body frame, R(ψ)ᵀ V_c, and the velocity through the water.
    u_c = cos_psi * current[..., 0] + sin_psi * current[..., 1]
    v_c = -sin_psi * current[..., 0] + cos_psi * current[..., 1]
    u_r, v_r = u - u_c, v - v_c
    m, x_g = model.mass, model.cg_x
    a_u, a_v, _ = model.added_mass

    thrust = propeller_thrust(state[..., N_LEFT : N_RIGHT + 1], model)
    left, right = thrust[..., 0], thrust[..., 1]
    crossflow_y, crossflow_n = crossflow_drag(v_r, r, model)

    # Rigid-body and added-mass Coriolis-centripetal forces, C(ν_r) ν_r, with the added
    # mass Munk moment in yaw left out as in Fossen's model (it would need more nonlinear
    # yaw damping to balance it).
    coriolis_x = -m * (x_g * r + v_r) * r - a_v * v_r * r
    coriolis_y = (m + a_u) * u_r * r
    coriolis_n = m * x_g * r * u_r
    force_x = left + right - model.surge_damping * u_r - coriolis_x
    force_y = crossflow_y - coriolis_y
    force_n = (
        p.pontoon_offset * (right - left)
        + crossflow_n
        - model.yaw_damping * (1.0 + p.yaw_quadratic_factor * np.abs(r)) * r
        - coriolis_n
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
) -> np.ndarray:
    """Advances Otter states by ``time_step`` with ``substeps`` fixed classical RK4 steps.

    The command, the current and the wind are held constant over the step (zero-order
    hold), as a discrete controller and a slowly varying environment deliver them. The
    heading is wrapped to ``(−π, π]`` at the end.

    Args:
        state: ``[x, y, ψ, u, v, r, n₁, n₂]``, shape ``(..., 8)``.
        propeller_command: ``(n₁, n₂)`` (rad/s), shape ``(..., 2)``.
        current: World-frame current (m/s), shape ``(..., 2)``.
        wind: World-frame wind (m/s), shape ``(..., 2)``.
        model: The Otter model.
        time_step: ``Δt`` (s).
        substeps: Number of RK4 steps inside ``Δt`` (≥ 1).

    Returns:
        The state after ``time_step``, shape ``(..., 8)``.
    """
    h = time_step / substeps
    x = np.asarray(state, dtype=float)
    for _ in range(substeps):
        k1 = otter_derivative(x, propeller_command, current, wind, model)
        k2 = otter_derivative(x + 0.5 * h * k1, propeller_command, current, wind, model)
        k3 = otter_derivative(x + 0.5 * h * k2, propeller_command, current, wind, model)
        k4 = otter_derivative(x + h * k3, propeller_command, current, wind, model)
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
