"""The Otter USV plant, its autopilot and the environment against known behaviour.

Reference figures are Fossen's (Handbook of Marine Craft Hydrodynamics and Motion Control,
2021, and the Python Vehicle Simulator's ``otter.py``): X_u = 24.4 g / U_max with
U_max = 6 kn, so a constant total thrust T gives the steady surge speed T / X_u; one
propeller at full speed turns the Otter on a circle of about 5 m at about 1.5 m/s.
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
    otter_derivative,
    otter_model,
    otter_step,
    propeller_speed_for_thrust,
    propeller_thrust,
    wind_load,
)
from usv_drake.systems.environment import Environment
from usv_drake.systems.otter_plant import OtterPlant

MODEL = otter_model()
CALM = np.zeros(2)
DT = 0.1


def sail(state, command, seconds, current=CALM, wind=CALM, substeps=2):
    """Advances one Otter with a constant propeller command; returns every state."""
    states = [np.asarray(state, dtype=float)]
    for _ in range(round(seconds / DT)):
        states.append(otter_step(states[-1], command, current, wind, MODEL, DT, substeps))
    return np.array(states)


def at_rest(heading=0.0):
    return np.array([0.0, 0.0, heading, 0.0, 0.0, 0.0, 0.0, 0.0])


def test_surge_damping_is_fossens():
    expected = 24.4 * GRAVITY / (6 * KNOT)
    assert MODEL.surge_damping == pytest.approx(expected, rel=1e-14)
    assert MODEL.surge_damping == pytest.approx(77.55, abs=0.01)
    # Mass and inertia of the horizontal plane, from the published parameters.
    np.testing.assert_allclose(
        MODEL.mass_matrix, [[85.5, 0, 0], [0, 162.5, 11.0], [0, 11.0, 41.445078125]], rtol=1e-12
    )


@pytest.mark.parametrize(("thrust", "speed"), [(60.0, 0.77), (120.0, 1.55), (200.0, 2.58)])
def test_steady_surge_speed_is_thrust_over_x_u(thrust, speed):
    n = float(propeller_speed_for_thrust(np.array(thrust / 2), MODEL))
    assert 2 * float(propeller_thrust(np.array(n), MODEL)) == pytest.approx(thrust, rel=1e-12)
    states = sail(at_rest(), np.array([n, n]), 60.0)
    final = states[-1]
    # Straight ahead, no sway or yaw, and the speed of the linear damping law.
    assert final[3] == pytest.approx(thrust / MODEL.surge_damping, rel=1e-9)
    assert final[3] == pytest.approx(speed, abs=0.005)
    assert abs(final[4]) < 1e-12 and abs(final[5]) < 1e-12
    assert final[1] == 0.0 and final[2] == 0.0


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
    assert u == pytest.approx(120.0 / MODEL.surge_damping, rel=1e-9)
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


def test_one_propeller_at_full_speed_turns_a_circle_of_about_5_m():
    radius, speed, yaw_rate, steady = turning_circle()
    print(f"turning circle: radius {radius:.3f} m at {speed:.3f} m/s, r = {yaw_rate:.4f} rad/s")
    assert radius == pytest.approx(5.0, rel=0.25)
    assert speed == pytest.approx(1.5, rel=0.25)
    # The left propeller pushes the bow to starboard: clockwise, r < 0, with z up.
    assert yaw_rate < 0
    # A steady turn: speed over the circle is the yaw rate times the radius.
    assert speed == pytest.approx(abs(yaw_rate) * radius, rel=0.01)
    assert np.ptp(steady[:, 5]) < 1e-6


def test_rk4_substeps_agree():
    # A hard manoeuvre (full turn, then reversing one propeller) in a current and a wind.
    command = np.array([MODEL.n_max, 0.0])
    current, wind = np.array([0.2, -0.1]), np.array([-4.0, 3.0])
    one = sail(at_rest(), command, 30.0, current=current, wind=wind, substeps=1)
    four = sail(at_rest(), command, 30.0, current=current, wind=wind, substeps=4)
    np.testing.assert_allclose(one[-1, :2], four[-1, :2], atol=1e-5)
    np.testing.assert_allclose(one[-1, 3:6], four[-1, 3:6], atol=1e-6)


def test_propeller_and_speed_limits_hold():
    # Commanding twice the largest shaft speed: the propellers saturate at n_max and the
    # Otter tops out at U_max = 6 kn.
    states = sail(at_rest(), np.array([2 * MODEL.n_max, 2 * MODEL.n_max]), 60.0)
    assert np.all(states[:, 6:8] <= MODEL.n_max + 1e-9)
    assert np.all(states[:, 3] <= 6 * KNOT + 1e-9)
    assert states[-1, 3] == pytest.approx(6 * KNOT, rel=1e-9)
    reverse = sail(at_rest(), np.array([-2 * MODEL.n_max, -2 * MODEL.n_max]), 60.0)
    assert np.all(reverse[:, 6:8] >= MODEL.n_min - 1e-9)
    # Reverse bollard pull is 13.6 kg·g against 24.4 kg·g forward.
    assert reverse[-1, 3] == pytest.approx(-13.6 / 24.4 * 6 * KNOT, rel=1e-9)


def test_propeller_lag_is_first_order():
    states = sail(at_rest(), np.array([50.0, -50.0]), 1.0)
    # After one time constant (1 s) the shaft speed is 1 - 1/e of the step.
    np.testing.assert_allclose(
        states[-1, 6:8], [50 * (1 - math.exp(-1)), -50 * (1 - math.exp(-1))], rtol=1e-6
    )


def autopilot_sail(command, seconds, params, start=None, current=CALM):
    state = at_rest() if start is None else start
    states = [state]
    for _ in range(round(seconds / DT)):
        s = states[-1]
        n = autopilot_command(np.asarray(command, float), s[2], s[3:6], current, MODEL, params)
        states.append(otter_step(s, n, current, CALM, MODEL, DT, 2))
    return np.array(states)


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


def test_autopilot_speed_limit_and_tracking():
    params = AutopilotParams(max_speed=2.0)
    states = autopilot_sail([3.0, 3.0], 60.0, params)
    # The surge loop overshoots its set point by 1.2 % (the propellers lag by 1 s).
    print(f"speed limit 2.0: peak surge {states[:, 3].max():.4f} m/s")
    assert np.all(states[:, 3] <= 2.0 * 1.015)
    assert states[-1, 2] == pytest.approx(math.pi / 4, abs=1e-3)
    assert states[-1, 3] == pytest.approx(2.0, abs=1e-5)
    # Sway has no linear damping in Fossen's model (Y_v = 0): what is left of the turn's
    # side-slip decays slowly, by cross-flow drag alone.
    assert abs(states[-1, 4]) < 0.01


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


def test_propellers_off_the_vessel_drifts_with_the_current():
    direction = 1.0
    current = 0.5 * np.array([math.cos(direction), math.sin(direction)])
    # Moving with the water is an equilibrium: it drifts exactly with the current.
    drifting = np.array([0.0, 0.0, 0.3, *(0.5 * np.array([math.cos(0.7), math.sin(0.7)])), 0, 0, 0])
    states = sail(drifting, np.zeros(2), 30.0, current=current)
    np.testing.assert_allclose(ground_velocity(states[-1]), current, atol=1e-12)
    np.testing.assert_allclose(states[-1, :2], 30.0 * current, atol=1e-10)
    # At rest, bow into the current's direction: surge damping carries it up to the current.
    aligned = sail(at_rest(direction), np.zeros(2), 60.0, current=current)
    np.testing.assert_allclose(ground_velocity(aligned[-1]), current, atol=1e-9)
    # Spinning and sailing through the water: it stops spinning and ends up with the water.
    start = np.array([0.0, 0.0, 0.3, 1.0, -0.2, 0.3, 0.0, 0.0])
    spun = sail(start, np.zeros(2), 120.0, current=current)
    relative = [np.linalg.norm(ground_velocity(s) - current) for s in spun]
    assert abs(spun[-1, 5]) < 1e-4
    # The relative speed falls to 1 cm/s; sway, with no linear damping (Y_v = 0), goes last.
    assert relative[-1] < 0.01 and relative[-1] < 0.01 * relative[0]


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
        state = otter_step(state, np.zeros(2), environment[:2], CALM, MODEL, DT, 2)
        if k > 300:
            worst = max(worst, float(np.linalg.norm(ground_velocity(state) - environment[:2])))
    # The hull lags the turning current sideways, where only cross-flow drag acts: in a
    # quasi-steady balance M₂₂ a = ½ ρ T C_d L v² with a the current's largest sideways
    # acceleration 0.4 · 0.5 · 2π/300 m/s².
    p = MODEL.params
    acceleration = 0.4 * 0.5 * 2 * math.pi / 300.0
    drag = 0.5 * p.water_density * MODEL.draft * p.crossflow_drag_coefficient * p.length
    expected = math.sqrt(MODEL.mass_matrix[1, 1] * acceleration / drag)
    print(f"varying current: worst lag {worst:.4f} m/s, quasi-steady estimate {expected:.4f}")
    assert worst == pytest.approx(expected, rel=0.3)


def test_wind_from_astern_balances_the_surge_damping():
    wind = np.array([5.0, 0.0])
    states = sail(at_rest(), np.zeros(2), 120.0, wind=wind)
    u = states[-1, 3]
    p = MODEL.params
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


def test_payload_changes_the_mass_but_not_the_top_speed():
    light = otter_model(OtterParams(payload_mass=0.0))
    assert light.mass == 55.0 and light.mass_matrix[0, 0] == pytest.approx(60.5)
    assert light.max_speed == pytest.approx(MODEL.max_speed)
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
    # At rest in still water, a zero command leaves the propellers stopped.
    if command == (0.0, 0.0) and current == (0.0, 0.0) and body == (0.0, 0.0, 0.0):
        np.testing.assert_array_equal(n, [0.0, 0.0])
