"""The Otter USV plant, its autopilot and the environment against known behaviour.

Reference figures are Fossen's (Handbook of Marine Craft Hydrodynamics and Motion Control,
2021, and the Python Vehicle Simulator's ``otter.py``): X_u = 24.4 g / U_max with
U_max = 6 kn; a constant total thrust T gives the steady surge speed at which X_u u, less
the push of the payload's trim, equals T. Against Fossen's own program's output see
tests/test_otter_fidelity.py.
"""

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from usv_drake.model.environment import CurrentParams, EnvironmentParams, environment_at
from usv_drake.model.otter_autopilot import AutopilotParams, allocate_thrust, autopilot_command
from usv_drake.model.otter_dynamics import (
    GRAVITY,
    KNOT,
    OtterParams,
    heel_angle,
    otter_derivative,
    otter_model,
    otter_step,
    payload_load,
    propeller_speed_for_thrust,
    propeller_thrust,
    steady_surge_speed,
    surge_resistance,
    trim_angle,
    trim_force,
    wind_load,
)
from usv_drake.systems.environment import Environment
from usv_drake.systems.otter_plant import OtterPlant

MODEL = otter_model()
BARE = otter_model(OtterParams(quasi_static_attitude=False))  # the bare 3-DOF reduction
CALM = np.zeros(2)
DT = 0.1


def sail(state, command, seconds, current=CALM, wind=CALM, substeps=2, model=MODEL):
    """Advances one Otter with a constant propeller command; returns every state."""
    states = [np.asarray(state, dtype=float)]
    for _ in range(round(seconds / DT)):
        states.append(otter_step(states[-1], command, current, wind, model, DT, substeps))
    return np.array(states)


def at_rest(heading=0.0):
    return np.array([0.0, 0.0, heading, 0.0, 0.0, 0.0, 0.0, 0.0])


def test_surge_damping_is_fossens():
    expected = 24.4 * GRAVITY / (6 * KNOT)
    assert MODEL.surge_damping == pytest.approx(expected, rel=1e-14)
    assert MODEL.surge_damping == pytest.approx(77.55, abs=0.01)


def test_mass_matrix_and_damping_from_hull_and_payload_positions():
    # The CG of the 55 kg hull at x = 0.2 m and the 25 kg payload at x = 0.05 m.
    x_g = (55 * 0.2 + 25 * 0.05) / 80
    assert MODEL.cg[0] == pytest.approx(0.153125, rel=1e-15)
    assert MODEL.cg[2] == pytest.approx((55 * -0.2 + 25 * -0.35) / 80, rel=1e-15)
    # Fossen's dyadic, yaw entry: the hull's radius of gyration 0.25 L, the hull moved by
    # the combined CG, the payload by its own position; then about the origin.
    i_z = 55 * (0.25 * 2.0) ** 2 + 55 * x_g**2 + 25 * 0.05**2
    m33 = i_z + 80 * x_g**2 + 1.7 * i_z
    np.testing.assert_allclose(
        MODEL.mass_matrix,
        [[80 + 5.5, 0, 0], [0, 80 + 82.5, 80 * x_g], [0, 80 * x_g, m33]],
        rtol=1e-14,
    )
    np.testing.assert_allclose(MODEL.mass_matrix, MODEL.mass_matrix.T, rtol=0, atol=0)
    assert m33 == pytest.approx(42.6514502, abs=1e-7)
    # Linear sway and yaw damping from 1 s time constants (Y_v is not zero).
    assert MODEL.sway_damping == pytest.approx(162.5, rel=1e-15)
    assert MODEL.yaw_damping == pytest.approx(m33, rel=1e-15)
    # Draft from the displacement, and Hoerner's coefficient at B/2T = 0.64.
    assert MODEL.draft == pytest.approx(80 / 1025 / (2 * 0.4 * 0.25 * 2.0), rel=1e-15)
    assert MODEL.crossflow_coefficient == pytest.approx(1.00418, abs=1e-5)
    assert MODEL.params.propeller_time_constant == 0.1


def test_trim_is_the_straight_running_equilibrium_of_the_6dof_model():
    u = np.linspace(-1.5, 3.3, 9)
    theta = trim_angle(u, MODEL)
    p = MODEL.params
    # Its own equation, to rounding: payload moment about the centre of flotation, pitch
    # restoring, the Munk and the heave damping moments.
    munk = 55.0 - 5.5
    residual = (
        MODEL.payload_weight * (p.flotation_centre_x - 0.05) * np.cos(theta)
        + MODEL.payload_weight * 0.35 * np.sin(theta)
        - MODEL.pitch_stiffness * theta
        + (munk * u**2 - p.flotation_centre_x * MODEL.heave_damping * u) * np.tan(theta)
    )
    np.testing.assert_allclose(residual, 0.0, atol=1e-12)
    assert np.all(theta < 0)  # bow down: the payload sits ahead of the centre of flotation
    # Fossen's README: about 0.028 rad at half thrust; the push is W_p sin|θ| forward.
    assert trim_angle(np.array(0.859), MODEL) == pytest.approx(-0.0277, abs=2e-4)
    np.testing.assert_allclose(trim_force(u, MODEL), -25 * GRAVITY * np.sin(theta))
    np.testing.assert_array_equal(trim_force(u, BARE), 0.0)
    # Held beyond the range where the 6-DOF hull keeps a pitch equilibrium.
    assert trim_angle(np.array(8.0), MODEL) == trim_angle(np.array(6.0), MODEL)
    assert np.isfinite(trim_angle(np.array(1e3), MODEL))


def test_heel_in_a_turn_is_outward_and_moves_the_payloads_weight():
    # A starboard turn (clockwise, r < 0 here) at 1.5 m/s: the CG above the water heels the
    # hull outward, to port (φ < 0, starboard down positive), by m z_g r u / (G44 + z_p W).
    u, r = np.array(1.5), np.array(-0.3)
    heel = float(heel_angle(u, r, MODEL))
    z_g = (55 * -0.2 + 25 * -0.35) / 80
    assert heel == pytest.approx(
        80 * z_g * 0.3 * 1.5 / (MODEL.roll_stiffness - 0.35 * 25 * GRAVITY)
    )
    assert -0.02 < heel < 0
    x, y, n = payload_load(u, r, MODEL)
    theta = float(trim_angle(u, MODEL))
    # The weight leans toward the low (port, +y) side and, 0.05 m ahead, turns the bow there.
    assert float(y) == pytest.approx(-25 * GRAVITY * math.sin(heel) * math.cos(theta))
    assert float(y) > 0 and float(n) == pytest.approx(0.05 * float(y))
    assert float(x) == pytest.approx(float(trim_force(u, MODEL)))
    # Mirror: the port turn heels to starboard by as much.
    assert float(heel_angle(u, -r, MODEL)) == -heel
    assert all(float(f) == 0.0 for f in payload_load(u, r, BARE))
    assert MODEL.roll_stiffness == pytest.approx(967.27, abs=0.01)  # ρ g ∇ GM_T, GM_T 1.23 m


@pytest.mark.slow
@pytest.mark.parametrize(
    ("thrust", "speed", "bare_speed"),
    [(60.0, 0.861, 0.774), (120.0, 1.643, 1.547), (200.0, 2.695, 2.579)],
)
def test_steady_surge_speed_balances_thrust_damping_and_trim(thrust, speed, bare_speed):
    n = float(propeller_speed_for_thrust(np.array(thrust / 2), MODEL))
    assert 2 * float(propeller_thrust(np.array(n), MODEL)) == pytest.approx(thrust, rel=1e-12)
    final = sail(at_rest(), np.array([n, n]), 60.0)[-1]
    # Straight ahead, no sway or yaw, at the speed where X_u u less the trim's push is T.
    assert float(surge_resistance(np.array(final[3]), MODEL)) == pytest.approx(thrust, rel=1e-9)
    assert final[3] == pytest.approx(float(steady_surge_speed(thrust, MODEL)), rel=1e-9)
    assert final[3] == pytest.approx(speed, abs=0.001)
    assert abs(final[4]) < 1e-12 and abs(final[5]) < 1e-12
    assert final[1] == 0.0 and final[2] == 0.0
    # Without the trim: the linear damping law, T / X_u.
    bare = sail(at_rest(), np.array([n, n]), 60.0, model=BARE)[-1]
    assert bare[3] == pytest.approx(thrust / BARE.surge_damping, rel=1e-9)
    assert bare[3] == pytest.approx(bare_speed, abs=0.001)


@pytest.mark.slow
def test_steady_surge_through_the_drake_plant():
    builder = DiagramBuilder()
    plant = builder.AddSystem(OtterPlant([1.0, 2.0, math.pi / 2], MODEL, DT, 2))
    n = float(propeller_speed_for_thrust(np.array(60.0), MODEL))
    command = builder.AddSystem(ConstantVectorSource([n, n]))
    environment = builder.AddSystem(Environment(EnvironmentParams()))
    builder.Connect(command.get_output_port(), plant.command_port)
    builder.Connect(environment.environment_port, plant.environment_port)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(60.0)
    context = plant.GetMyContextFromRoot(simulator.get_context())
    x, y, theta, vx, vy = plant.state_port.Eval(context)
    u, v, r = plant.body_velocity_port.Eval(context)
    assert u == pytest.approx(float(steady_surge_speed(120.0, MODEL)), rel=1e-9)
    # Heading north: the world velocity is the surge speed along +y.
    assert theta == pytest.approx(math.pi / 2)
    assert vy == pytest.approx(u, rel=1e-12) and abs(vx) < 1e-12
    assert x == pytest.approx(1.0, abs=1e-9) and y > 60.0
    np.testing.assert_allclose(plant.propeller_speed_port.Eval(context), [n, n], rtol=1e-9)


def turning_circle():
    """Radius, speed and yaw rate with the left propeller at full speed, the right off."""
    states = sail(at_rest(), np.array([MODEL.n_max, 0.0]), 200.0)
    steady = states[-1000:]  # the last 100 s: several full circles
    # Least-squares circle through the positions: x² + y² = 2 a x + 2 b y + c.
    xy = steady[:, :2]
    design = np.column_stack([2 * xy, np.ones(len(xy))])
    (a, b, c), *_ = np.linalg.lstsq(design, np.sum(xy**2, axis=1), rcond=None)
    radius = math.sqrt(c + a * a + b * b)
    speed = float(np.mean(np.hypot(steady[:, 3], steady[:, 4])))
    return radius, speed, float(np.mean(steady[:, 5])), steady


@pytest.mark.slow
def test_one_propeller_at_full_speed_turns_a_circle_of_about_5_m():
    radius, speed, yaw_rate, steady = turning_circle()
    print(f"turning circle: radius {radius:.3f} m at {speed:.3f} m/s, r = {yaw_rate:.4f} rad/s")
    # Fossen's otter.py: 5.02 m at 1.545 m/s (tests/test_otter_fidelity.py compares closely).
    assert radius == pytest.approx(5.02, rel=0.05)
    assert speed == pytest.approx(1.545, rel=0.05)
    # The left propeller pushes the bow to starboard: clockwise, r < 0, with z up.
    assert yaw_rate < 0
    # A steady turn: speed over the circle is the yaw rate times the radius.
    assert speed == pytest.approx(abs(yaw_rate) * radius, rel=0.01)
    assert np.ptp(steady[:, 5]) < 1e-6


@pytest.mark.slow
def test_rk4_substeps_agree():
    # A hard manoeuvre (a full turn from rest) in a current and a wind: the default two
    # substeps against eight (measured: 1.8e-4 m and 5e-6 m/s apart after 30 s; one
    # substep, h = T_n, is 3.7e-3 m off).
    command = np.array([MODEL.n_max, 0.0])
    current, wind = np.array([0.2, -0.1]), np.array([-4.0, 3.0])
    two = sail(at_rest(), command, 30.0, current=current, wind=wind, substeps=2)
    eight = sail(at_rest(), command, 30.0, current=current, wind=wind, substeps=8)
    np.testing.assert_allclose(two[-1, :2], eight[-1, :2], atol=3e-4)
    np.testing.assert_allclose(two[-1, 3:6], eight[-1, 3:6], atol=1e-5)


@pytest.mark.slow
def test_propeller_and_speed_limits_hold():
    # Commanding twice the largest shaft speed: the propellers saturate at n_max and the
    # Otter tops out at Fossen's 3.220 m/s (6 kn, 3.086 m/s, without the trim's push).
    states = sail(at_rest(), np.array([2 * MODEL.n_max, 2 * MODEL.n_max]), 60.0)
    assert np.all(states[:, 6:8] <= MODEL.n_max + 1e-9)
    assert np.all(states[:, 3] <= MODEL.max_speed + 1e-9)
    assert states[-1, 3] == pytest.approx(MODEL.max_speed, rel=1e-9)
    assert MODEL.max_speed == pytest.approx(3.2197, abs=1e-4)
    assert BARE.max_speed == pytest.approx(6 * KNOT, rel=1e-12)
    reverse = sail(at_rest(), np.array([-2 * MODEL.n_max, -2 * MODEL.n_max]), 60.0)
    assert np.all(reverse[:, 6:8] >= MODEL.n_min - 1e-9)
    # Reverse bollard pull is 13.6 kg·g against 24.4 kg·g forward.
    expected = float(steady_surge_speed(-13.6 * GRAVITY, MODEL))
    assert reverse[-1, 3] == pytest.approx(expected, rel=1e-9)
    bare = sail(at_rest(), np.array([-2 * BARE.n_max, -2 * BARE.n_max]), 60.0, model=BARE)
    assert bare[-1, 3] == pytest.approx(-13.6 / 24.4 * 6 * KNOT, rel=1e-9)


def test_propeller_lag_is_first_order():
    slow = otter_model(OtterParams(propeller_time_constant=1.0))
    states = sail(at_rest(), np.array([50.0, -50.0]), 1.0, model=slow)
    # After one time constant (1 s) the shaft speed is 1 - 1/e of the step.
    np.testing.assert_allclose(
        states[-1, 6:8], [50 * (1 - math.exp(-1)), -50 * (1 - math.exp(-1))], rtol=1e-6
    )
    # Fossen's 0.1 s, integrated with the default substeps: within 1e-4 of the law.
    fast = sail(at_rest(), np.array([50.0, -50.0]), 0.1, substeps=2)
    np.testing.assert_allclose(
        fast[-1, 6:8], [50 * (1 - math.exp(-1)), -50 * (1 - math.exp(-1))], rtol=1e-3
    )


def autopilot_sail(command, seconds, params, start=None, current=CALM):
    state = at_rest() if start is None else start
    states = [state]
    for _ in range(round(seconds / DT)):
        s = states[-1]
        n = autopilot_command(np.asarray(command, float), s[2], s[3:6], current, MODEL, params)
        states.append(otter_step(s, n, current, CALM, MODEL, DT, 2))
    return np.array(states)


@pytest.mark.slow
def test_autopilot_turn_rate_limit_holds_in_a_u_turn():
    params = AutopilotParams(max_turn_rate=0.2)
    # Sailing east at 1.5 m/s, then told to go west: the hardest turn there is.
    cruising = autopilot_sail([1.5, 0.0], 30.0, params)
    states = autopilot_sail([-1.5, 0.0], 60.0, params, start=cruising[-1])
    peak = np.max(np.abs(states[:, 5]))
    print(f"U-turn: peak yaw rate {peak:.4f} rad/s against the limit 0.2")
    assert peak <= 0.2 * 1.05
    assert peak >= 0.2 * 0.9  # it does turn at about the limit
    assert np.cos(states[-1, 2]) < -0.999  # heading west at the end
    assert states[-1, 3] == pytest.approx(1.5, abs=0.02)


@pytest.mark.slow
def test_autopilot_speed_limit_and_tracking():
    params = AutopilotParams(max_speed=2.0)
    states = autopilot_sail([3.0, 3.0], 60.0, params)
    # The surge loop's feed-forward is the resistance at the set point (damping less the
    # trim's push) and the propellers lag 0.1 s: no overshoot to speak of.
    print(f"speed limit 2.0: peak surge {states[:, 3].max():.6f} m/s")
    assert np.all(states[:, 3] <= 2.0 * 1.001)
    assert states[-1, 2] == pytest.approx(math.pi / 4, abs=1e-3)
    assert states[-1, 3] == pytest.approx(2.0, abs=1e-5)
    # Sway is damped linearly (Y_v = M₂₂ / 1 s): the turn's side-slip is gone.
    assert abs(states[-1, 4]) < 1e-6


@pytest.mark.slow
def test_autopilot_compensates_a_known_current():
    current = np.array([0.0, 0.4])  # a cross current from the south
    on = autopilot_sail([1.0, 0.0], 120.0, AutopilotParams(), current=current)
    off = autopilot_sail(
        [1.0, 0.0], 120.0, AutopilotParams(current_compensation=False), current=current
    )

    np.testing.assert_allclose(ground_velocity(on[-1]), [1.0, 0.0], atol=0.02)
    # Without compensation the vessel points east and is set north by the current.
    np.testing.assert_allclose(ground_velocity(off[-1]), [1.0, 0.4], atol=0.05)


def test_allocation_keeps_thrusts_within_limits_and_yaw_first():
    p = MODEL.params
    for surge in np.linspace(-400, 400, 17):
        for yaw in np.linspace(-120, 120, 13):
            left, right = allocate_thrust(np.array(surge), np.array(yaw), MODEL)
            assert -p.max_reverse_thrust - 1e-9 <= left <= p.max_forward_thrust + 1e-9
            assert -p.max_reverse_thrust - 1e-9 <= right <= p.max_forward_thrust + 1e-9
            feasible_yaw = min(
                abs(yaw), p.pontoon_offset * (p.max_forward_thrust + p.max_reverse_thrust)
            )
            assert p.pontoon_offset * (right - left) == pytest.approx(
                math.copysign(feasible_yaw, yaw)
            )
    left, right = allocate_thrust(np.array(100.0), np.array(10.0), MODEL)
    assert left + right == pytest.approx(100.0) and p.pontoon_offset * (
        right - left
    ) == pytest.approx(10.0)


def ground_velocity(state):
    c, s = math.cos(state[2]), math.sin(state[2])
    return np.array([c * state[3] - s * state[4], s * state[3] + c * state[4]])


@pytest.mark.slow
def test_propellers_off_the_vessel_drifts_with_the_current():
    # The bare 3-DOF model: moving with the water is an equilibrium, it drifts exactly
    # with the current.
    direction = 1.0
    current = 0.5 * np.array([math.cos(direction), math.sin(direction)])
    drifting = np.array([0.0, 0.0, 0.3, *(0.5 * np.array([math.cos(0.7), math.sin(0.7)])), 0, 0, 0])
    states = sail(drifting, np.zeros(2), 30.0, current=current, model=BARE)
    np.testing.assert_allclose(ground_velocity(states[-1]), current, atol=1e-12)
    np.testing.assert_allclose(states[-1, :2], 30.0 * current, atol=1e-10)
    # At rest, bow into the current's direction: surge damping carries it up to the current.
    aligned = sail(at_rest(direction), np.zeros(2), 60.0, current=current, model=BARE)
    np.testing.assert_allclose(ground_velocity(aligned[-1]), current, atol=1e-9)
    # Spinning and sailing through the water: it stops spinning and ends up with the water
    # (sway and yaw are damped with 1 s time constants).
    start = np.array([0.0, 0.0, 0.3, 1.0, -0.2, 0.3, 0.0, 0.0])
    spun = sail(start, np.zeros(2), 120.0, current=current, model=BARE)
    relative = [np.linalg.norm(ground_velocity(s) - current) for s in spun]
    assert abs(spun[-1, 5]) < 1e-9
    assert relative[-1] < 1e-9
    # With Fossen's trim the payload's weight pushes a trimmed hull ahead through the
    # water, propellers off: 8 cm/s along the bow, as his 6-DOF model's equilibrium.
    creep = float(steady_surge_speed(0.0, MODEL))
    assert creep == pytest.approx(0.0826, abs=1e-4)
    trimmed = sail(at_rest(direction), np.zeros(2), 60.0, current=current)
    bow = np.array([math.cos(direction), math.sin(direction)])
    np.testing.assert_allclose(ground_velocity(trimmed[-1]), current + creep * bow, atol=1e-9)


def test_slowly_varying_current_is_followed():
    params = EnvironmentParams(
        current=CurrentParams(speed=0.4, direction=0.5, direction_amplitude=0.5, period=300.0)
    )
    np.testing.assert_allclose(
        environment_at(params, 0.0)[:2], [0.4 * math.cos(0.5), 0.4 * math.sin(0.5)]
    )
    np.testing.assert_allclose(
        environment_at(params, 75.0)[:2], [0.4 * math.cos(1.0), 0.4 * math.sin(1.0)]
    )
    state = at_rest(0.5)
    worst = 0.0
    for k in range(1500):
        environment = environment_at(params, k * DT)
        state = otter_step(state, np.zeros(2), environment[:2], CALM, BARE, DT, 2)
        if k > 300:
            worst = max(worst, float(np.linalg.norm(ground_velocity(state) - environment[:2])))
    # The (bare) hull lags the turning current sideways: in a quasi-steady balance
    # M₂₂ a = Y_v v + ½ ρ T C_d L' v², with a the current's largest sideways acceleration
    # 0.4 · 0.5 · 2π/300 m/s² and L' = 1.05 L (Fossen's 21 stations, L/20 each).
    p = BARE.params
    acceleration = 0.4 * 0.5 * 2 * math.pi / 300.0
    drag = 0.5 * p.crossflow_water_density * BARE.draft * BARE.crossflow_coefficient * 1.05 * 2.0
    damping = BARE.sway_damping
    expected = (
        -damping + math.sqrt(damping**2 + 4 * drag * BARE.mass_matrix[1, 1] * acceleration)
    ) / (2 * drag)
    print(f"varying current: worst lag {worst:.5f} m/s, quasi-steady estimate {expected:.5f}")
    assert worst == pytest.approx(expected, rel=0.1)


def test_wind_from_astern_balances_the_surge_damping():
    wind = np.array([5.0, 0.0])
    states = sail(at_rest(), np.zeros(2), 120.0, wind=wind, model=BARE)
    u = states[-1, 3]
    p = BARE.params
    coefficient = 0.5 * p.air_density * p.wind_coefficients[0] * p.frontal_wind_area
    # c (V - u)² = X_u u, the root below V.
    a, b, c = coefficient, -(2 * coefficient * 5.0 + MODEL.surge_damping), coefficient * 25.0
    expected = (-b - math.sqrt(b * b - 4 * a * c)) / (2 * a)
    assert u == pytest.approx(expected, rel=1e-9)
    assert 0.0 < u < 0.1


def test_wind_load_directions():
    load = wind_load(np.array([[0.0, 0.0], [-5.0, 0.0], [0.0, 5.0], [-5.0, -5.0]]), MODEL)
    np.testing.assert_array_equal(load[0], [0.0, 0.0, 0.0])
    assert load[1][0] < 0 and load[1][1] == 0  # head wind pushes back
    assert load[2][1] > 0 and abs(load[2][0]) < 1e-12  # wind to port pushes to port
    # From the port bow (blowing toward starboard-aft): a positive c_n turns the bow to
    # port, into the wind, which is counter-clockwise.
    assert load[3][2] > 0
    assert load[3][2] == pytest.approx(
        0.5
        * 1.226
        * 50.0
        * MODEL.params.wind_coefficients[2]
        * 0.7
        * 2.0
        * math.sin(2 * math.atan2(-5, -5))
    )


def test_dynamics_broadcast_over_a_fleet():
    rng = np.random.default_rng(7)
    states = rng.normal(size=(5, 8))
    commands = rng.uniform(-100, 100, size=(5, 2))
    currents = rng.normal(size=(5, 2)) * 0.3
    winds = rng.normal(size=(5, 2)) * 4
    together = otter_derivative(states, commands, currents, winds, MODEL)
    for i in range(5):
        alone = otter_derivative(states[i], commands[i], currents[i], winds[i], MODEL)
        np.testing.assert_allclose(together[i], alone, rtol=1e-13, atol=1e-13)
    stepped = otter_step(states, commands, currents, winds, MODEL, DT, 2)
    np.testing.assert_allclose(
        stepped[3],
        otter_step(states[3], commands[3], currents[3], winds[3], MODEL, DT, 2),
        rtol=1e-13,
    )


def test_payload_changes_the_mass_and_through_the_trim_the_top_speed():
    light = otter_model(OtterParams(payload_mass=0.0))
    assert light.mass == 55.0 and light.mass_matrix[0, 0] == pytest.approx(60.5)
    # No payload, no trim's push: the top speed is U_max, as without the trim.
    assert light.max_speed == pytest.approx(BARE.max_speed, rel=1e-12)
    assert MODEL.max_speed > light.max_speed
    with pytest.raises(ValueError, match="hull_mass"):
        otter_model(OtterParams(hull_mass=0.0))


finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False)


@settings(max_examples=200, deadline=None)
@example(command=(0.0, 0.0), heading=0.0, body=(0.0, 0.0, 0.0), current=(0.0, 0.0))
@given(
    command=st.tuples(finite, finite),
    heading=st.floats(min_value=-10, max_value=10, allow_nan=False),
    body=st.tuples(
        st.floats(-5, 5, allow_nan=False),
        st.floats(-5, 5, allow_nan=False),
        st.floats(-2, 2, allow_nan=False),
    ),
    current=st.tuples(st.floats(-2, 2, allow_nan=False), st.floats(-2, 2, allow_nan=False)),
)
def test_autopilot_commands_are_finite_and_within_the_propeller_limits(
    command, heading, body, current
):
    n = autopilot_command(
        np.array(command), heading, np.array(body), np.array(current), MODEL, AutopilotParams()
    )
    assert np.all(np.isfinite(n))
    assert np.all(n <= MODEL.n_max + 1e-9) and np.all(n >= MODEL.n_min - 1e-9)
    # At rest in still water, a zero command holds the hull still: both propellers pull
    # back, evenly, the push of the payload's trim.
    if command == (0.0, 0.0) and current == (0.0, 0.0) and body == (0.0, 0.0, 0.0):
        assert n[0] == n[1] < 0
        total = 2 * float(propeller_thrust(n[0], MODEL))
        assert total == pytest.approx(-float(trim_force(np.array(0.0), MODEL)), rel=1e-12)
