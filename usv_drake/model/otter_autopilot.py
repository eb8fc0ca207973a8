"""The Otter's low-level controller: velocity command → propeller speeds (pure NumPy).

The formation controllers ask for a velocity over ground in the world frame, as they would
of the paper's point vessel. A real hull cannot move sideways, so this law

1. subtracts the current (when compensating for it) to get the velocity wanted through
   the water, and points the bow along it: the desired heading ``ψ_d``;
2. turns toward it at a limited rate, ``r_d = sat(K_ψ · wrap(ψ_d − ψ), r_max)``, and asks
   the yaw moment ``τ_N = N_r (1 + q|r_d|) r_d − N_cf(v_r, r_d) − N_C(u_r, v_r, r_d) −
   N_p(u_r, r_d) + M₃₃ ω_r (r_d − r)``: what holds the desired rate at the measured surge
   and sway through the water (the damping, less the cross-flow drag's, the Coriolis and
   Munk and the heeled payload's moments) plus a rate loop of bandwidth ``ω_r``;
3. asks for the surge speed ``u_d = min(|w|, U_max) · max(cos e_ψ, 0)`` (slow down while
   pointing the wrong way, never reverse) with the force
   ``τ_X = R(u_d) + M₁₁ ω_u (u_d − u_r)``, with ``R`` the thrust that holds ``u_d``
   straight ahead (the surge damping less the trimmed payload's push, see
   :func:`~usv_drake.model.otter_dynamics.surge_resistance`);
4. allocates ``τ_X`` and ``τ_N`` to the two propellers
   (``T_l + T_r = τ_X``, ``l (T_r − T_l) = τ_N``), saturating with priority to the yaw
   moment, and inverts the thrust law to shaft speeds.

Below ``min_speed`` the command carries no usable direction: the law holds the heading
(``r_d = 0``) and stops.
"""

from dataclasses import dataclass

import numpy as np

from usv_drake.model import ieee_math
from usv_drake.model.constraints import not_negative, positive
from usv_drake.model.otter_dynamics import (
    OtterModel,
    coriolis_force,
    crossflow_drag,
    payload_load,
    propeller_speed_for_thrust,
    surge_resistance,
    world_to_body,
    wrap_angle,
)


@dataclass
class AutopilotParams:
    """Gains and limits of the Otter's autopilot; also the scenario's ``autopilot`` section.

    Attributes:
        heading_gain: ``K_ψ`` (1/s): desired turn rate per radian of heading error.
        max_turn_rate: ``r_max`` (rad/s): the turn-rate limit.
        yaw_rate_bandwidth: ``ω_r`` (1/s) of the yaw-rate loop.
        surge_bandwidth: ``ω_u`` (1/s) of the surge-speed loop.
        max_speed: ``U_max`` (m/s): the largest surge speed asked for; at most the Otter's
            top speed, 3.09 m/s.
        min_speed: Commands slower than this (m/s) hold the heading and stop.
        current_compensation: Subtract the current from the command (the current is
            taken as known, e.g. estimated from GNSS and the speed log).
    """

    heading_gain: float = positive(1.0)
    max_turn_rate: float = positive(0.35)
    yaw_rate_bandwidth: float = positive(2.0)
    surge_bandwidth: float = positive(1.0)
    max_speed: float = positive(2.5)
    min_speed: float = not_negative(0.05)
    current_compensation: bool = True


def allocate_thrust(surge_force: np.ndarray, yaw_moment: np.ndarray, model: OtterModel):
    """Splits a surge force and a yaw moment between the left and right propellers.

    The yaw moment is kept first (clipped to what the propellers can make at all); the
    surge force is then clipped to what is left, so that both thrusts stay within their
    limits and turning is never lost to speed.

    Args:
        surge_force: ``τ_X`` (N), shape ``(...)``.
        yaw_moment: ``τ_N`` (N·m), shape ``(...)``.
        model: The Otter model.

    Returns:
        ``(T_left, T_right)`` (N), two arrays of shape ``(...)``.
    """
    p = model.params
    lever = p.pontoon_offset
    half_range = 0.5 * (p.max_forward_thrust + p.max_reverse_thrust)
    difference = np.minimum(np.maximum(yaw_moment / lever, -2.0 * half_range), 2.0 * half_range)
    # T_l = τ_X/2 − Δ/2, T_r = τ_X/2 + Δ/2 must both lie in [−T_rev, T_fwd].
    half_difference = 0.5 * np.abs(difference)
    low = -p.max_reverse_thrust + half_difference
    high = p.max_forward_thrust - half_difference
    half_surge = np.minimum(np.maximum(0.5 * surge_force, low), high)
    return half_surge - 0.5 * difference, half_surge + 0.5 * difference


def autopilot_command(
    velocity_command: np.ndarray,
    heading: np.ndarray,
    body_velocity: np.ndarray,
    current: np.ndarray,
    model: OtterModel,
    params: AutopilotParams,
) -> np.ndarray:
    """Propeller speed commands that make an Otter follow a velocity command.

    Args:
        velocity_command: Wanted velocity over ground, world frame (m/s), shape ``(..., 2)``.
        heading: ``ψ`` (rad), shape ``(...)``.
        body_velocity: ``[u, v, r]`` over ground, shape ``(..., 3)``.
        current: The current, world frame (m/s), shape ``(..., 2)``.
        model: The Otter model.
        params: The autopilot's gains and limits.

    Returns:
        ``(n_left, n_right)`` (rad/s), shape ``(..., 2)``.
    """
    wanted = velocity_command - current if params.current_compensation else velocity_command
    speed = ieee_math.hypot_array(wanted[..., 0], wanted[..., 1])
    moving = speed >= params.min_speed
    desired_heading = ieee_math.atan2_array(wanted[..., 1], wanted[..., 0])
    error = np.where(moving, wrap_angle(desired_heading - heading), 0.0)
    desired_rate = np.minimum(
        np.maximum(params.heading_gain * error, -params.max_turn_rate), params.max_turn_rate
    )
    desired_surge = np.where(
        moving,
        np.minimum(speed, params.max_speed) * np.maximum(ieee_math.cos_array(error), 0.0),
        0.0,
    )

    yaw_rate = body_velocity[..., 2]
    through_water = body_velocity[..., :2] - world_to_body(current, heading)
    relative_surge, relative_sway = through_water[..., 0], through_water[..., 1]
    mass = model.mass_matrix
    quadratic = model.params.yaw_quadratic_factor
    # The yaw moment that holds r_d at the measured surge and sway: the damping, less the
    # cross-flow drag's, the Coriolis (Munk) and the heeled payload's moments there; then
    # the rate loop.
    _, crossflow = crossflow_drag(relative_sway, desired_rate, model)
    _, _, coriolis = coriolis_force(mass, relative_surge, relative_sway, desired_rate)
    _, _, payload = payload_load(relative_surge, desired_rate, model)
    hold = model.yaw_damping * (1.0 + quadratic * np.abs(desired_rate)) * desired_rate
    rate_loop = mass[2, 2] * params.yaw_rate_bandwidth * (desired_rate - yaw_rate)
    yaw_moment = hold - crossflow - coriolis - payload + rate_loop
    surge_force = surge_resistance(desired_surge, model) + mass[0, 0] * params.surge_bandwidth * (
        desired_surge - relative_surge
    )
    left, right = allocate_thrust(surge_force, yaw_moment, model)
    return np.stack(
        [propeller_speed_for_thrust(left, model), propeller_speed_for_thrust(right, model)],
        axis=-1,
    )
