"""The CBF safety filter: the exact 2-D QP, Drake's QP, and the discrete-time guarantee.

Scenes are integrated with the kinematic plant's own update law (``v⁺ = confine(v, u)``,
``p⁺ = p + Δt v⁺``), with every nominal command aimed at contact: at another vessel or
an obstacle's centre, at 1.5 times the speed limit.
"""

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from usv_drake.model.cbf import (
    Motion,
    brake,
    engagement_distance,
    filter_command,
    filter_fleet,
    max_rate,
    obstacle_rows,
    uncooperative_rows,
    velocity_box,
    vessel_rows,
)
from usv_drake.model.halfplanes import project
from usv_drake.model.limits import confine
from usv_drake.systems.safety_qp import solve_safety_qp

V_MAX = A_MAX = 0.5
DT = 0.1
HULL = 0.25
MARGIN = 0.1
#: Rounding of ``p + Δt v`` and of the distances themselves; far below any physical scale.
ROUNDING = 1e-9

SETTINGS = settings(
    max_examples=int(os.environ.get("USV_PROPERTY_EXAMPLES", "40")),
    derandomize=not os.environ.get("USV_PROPERTY_RANDOM"),
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


def random_problem(rng):
    rows = int(rng.integers(0, 8))
    velocity = rng.uniform(-V_MAX, V_MAX, 2)
    lower, upper = velocity_box(velocity, V_MAX, A_MAX, DT)
    normals = rng.normal(size=(rows, 2))
    offsets = normals @ velocity + rng.normal(scale=0.05, size=rows)
    nominal = rng.uniform(-0.6, 0.6, 2)
    return nominal, normals, offsets, lower, upper


def test_exact_projection_agrees_with_clarabel_within_1e_9():
    rng = np.random.default_rng(7)
    feasible = infeasible = 0
    for _ in range(500):
        nominal, normals, offsets, lower, upper = random_problem(rng)
        exact = project(nominal, normals, offsets, lower, upper)
        qp = solve_safety_qp(nominal, normals, offsets, lower, upper, "clarabel")
        assert bool(qp.feasible) == bool(exact.feasible)
        if exact.feasible:
            feasible += 1
            np.testing.assert_allclose(qp.point, exact.point, rtol=0, atol=1e-9)
        else:
            infeasible += 1
            assert np.all(np.isfinite(qp.point))
    # Both kinds of problem were exercised.
    assert feasible > 100 and infeasible > 40


def test_exact_projection_agrees_with_osqp_where_osqp_converges():
    rng = np.random.default_rng(7)
    unsolved = 0
    for _ in range(500):
        nominal, normals, offsets, lower, upper = random_problem(rng)
        exact = project(nominal, normals, offsets, lower, upper)
        qp = solve_safety_qp(nominal, normals, offsets, lower, upper, "osqp")
        if qp.feasible:
            np.testing.assert_allclose(qp.point, exact.point, rtol=0, atol=1e-9)
        elif exact.feasible:
            unsolved += 1  # a degenerate vertex: OSQP ran out of iterations
    assert unsolved <= 2


def test_fleet_solution_equals_per_vessel_solutions():
    rng = np.random.default_rng(3)
    positions = rng.uniform(-3, 3, (8, 2))
    velocities = rng.uniform(-V_MAX, V_MAX, (8, 2))
    obstacles = np.array([[0.0, 0.0, 0.5], [2.0, -1.0, 0.3]])
    nominal = -positions
    rate = max_rate(V_MAX, A_MAX, DT)
    fleet = filter_fleet(
        nominal, positions, velocities, obstacles, None, HULL, MARGIN, rate, V_MAX, A_MAX, DT
    )
    for i in range(8):
        others = np.delete(positions, i, axis=0)
        vn, vb = vessel_rows(positions[i], others, HULL, MARGIN, rate)
        on, ob = obstacle_rows(positions[i], obstacles, None, HULL, MARGIN, rate)
        lower, upper = velocity_box(velocities[i], V_MAX, A_MAX, DT)
        qp = solve_safety_qp(nominal[i], np.vstack([vn, on]), np.hstack([vb, ob]), lower, upper)
        if qp.feasible:
            assert fleet.feasible[i]
            np.testing.assert_allclose(fleet.command[i], qp.point, rtol=0, atol=1e-9)
        else:
            assert not fleet.feasible[i]


def test_slack_rows_change_nothing():
    velocity = np.array([0.3, -0.2])
    nominal = np.array([2.0, 0.1])
    normals, offsets = obstacle_rows(
        np.zeros(2), np.array([[20.0, 0.0, 1.0]]), None, HULL, MARGIN, 0.4
    )
    result = filter_command(nominal, velocity, normals, offsets, V_MAX, A_MAX, DT)
    assert result.feasible
    np.testing.assert_array_equal(result.command, confine(velocity, nominal, V_MAX, A_MAX, DT))


def test_an_infeasible_qp_brakes_and_reports_without_nan():
    # Two vessels on the same spot: h < 0 and the row 0·u ≥ positive cannot hold.
    velocity = np.array([0.4, -0.5])
    normals, offsets = vessel_rows(np.ones(2), np.ones((1, 2)), HULL, MARGIN, 0.4)
    result = filter_command(np.zeros(2), velocity, normals, offsets, V_MAX, A_MAX, DT)
    assert not result.feasible
    np.testing.assert_allclose(result.command, [0.35, -0.45], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(result.command, brake(velocity, V_MAX, A_MAX, DT))
    lower, upper = velocity_box(velocity, V_MAX, A_MAX, DT)
    qp = solve_safety_qp(np.zeros(2), normals, offsets, lower, upper)
    assert not qp.feasible and np.all(np.isfinite(qp.point))
    # A box cut away entirely by an ordinary row is infeasible too, in both solvers.
    far = (np.array([[1.0, 0.0]]), np.array([0.9]))
    assert not project(np.zeros(2), *far, lower, upper).feasible
    assert not solve_safety_qp(np.zeros(2), *far, lower, upper, "clarabel").feasible


def test_max_rate_at_the_papers_limits():
    rho = 0.9 / math.sqrt(1.0 + 0.81)
    assert max_rate(V_MAX, A_MAX, DT) == pytest.approx(rho * 0.5 / (math.sqrt(2) * 0.5), 1e-15)
    assert max_rate(V_MAX, A_MAX, DT) == pytest.approx(0.47303, abs=1e-5)
    assert max_rate(V_MAX, A_MAX, DT, obstacle_speed=0.5) == pytest.approx(
        rho * 0.5 / (math.sqrt(2) * 0.5 + 0.5), 1e-15
    )
    # α Δt = ρ β / √2 stays below 1, as the guarantee needs.
    assert max_rate(0.5, 4.99, DT) * DT < 1.0
    with pytest.raises(ValueError, match="needs 0 < a·Δt < v_max"):
        max_rate(0.5, 10.0, DT)


def test_rows_beyond_the_engagement_distance_never_bind():
    rate = max_rate(V_MAX, A_MAX, DT)
    safe = 2 * HULL + MARGIN
    reach = engagement_distance(rate, V_MAX, safe, share=0.5)
    rng = np.random.default_rng(11)
    for _ in range(200):
        velocity = rng.uniform(-V_MAX, V_MAX, 2)
        lower, upper = velocity_box(velocity, V_MAX, A_MAX, DT)
        angle = rng.uniform(0, 2 * np.pi)
        other = (reach * (1 + 1e-9)) * np.array([math.cos(angle), math.sin(angle)])
        normals, offsets = vessel_rows(np.zeros(2), other[None], HULL, MARGIN, rate)
        corners = np.array([[x, y] for x in (lower[0], upper[0]) for y in (lower[1], upper[1])])
        assert np.all(corners @ normals[0] >= offsets[0])
    # Just inside, head-on at full speed, the row binds.
    other = np.array([reach * (1 - 1e-3) / math.sqrt(2)] * 2)
    normals, offsets = vessel_rows(np.zeros(2), other[None], HULL, MARGIN, rate)
    assert np.array([V_MAX, V_MAX]) @ normals[0] < offsets[0]


def test_uncooperative_rows_hold_for_every_move_of_the_other():
    rng = np.random.default_rng(5)
    rate = max_rate(V_MAX, A_MAX, DT)
    for _ in range(200):
        p, q = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2)
        if np.hypot(*(p - q)) <= 2 * HULL + MARGIN:
            continue
        vp, vq = rng.uniform(-V_MAX, V_MAX, (2, 2))
        normals, offsets = uncooperative_rows(
            p, q[None], vq[None], HULL, MARGIN, rate, V_MAX, A_MAX, DT
        )
        result = filter_command(-(p - q), vp, normals, offsets, V_MAX, A_MAX, DT)
        if not result.feasible:
            continue
        h = np.sum((p - q) ** 2) - (2 * HULL + MARGIN) ** 2
        lower, upper = velocity_box(vq, V_MAX, A_MAX, DT)
        for other in rng.uniform(lower, upper, (20, 2)):
            gap = p + DT * result.command - (q + DT * other)
            assert np.sum(gap**2) - (2 * HULL + MARGIN) ** 2 >= (1 - rate * DT) * h - 1e-12


def clearances(positions, obstacles):
    """Smallest hull-to-hull and hull-to-surface distance."""
    gaps = [np.inf]
    if len(positions) > 1:
        i, j = np.triu_indices(len(positions), 1)
        gaps.append(np.min(np.hypot(*(positions[i] - positions[j]).T)) - 2 * HULL)
    if len(obstacles):
        d = positions[:, None, :] - obstacles[None, :, :2]
        gaps.append(np.min(np.hypot(d[..., 0], d[..., 1]) - obstacles[None, :, 2]) - HULL)
    return min(gaps)


def run_scene(seed, vessels, obstacles, moving_speed, steps=250, split="rest"):
    """Drives a random scene toward contact; returns clearances and feasibility per step."""
    rng = np.random.default_rng(seed)
    positions = rng.uniform(-3.0, 3.0, (vessels, 2))
    field = np.column_stack([rng.uniform(-3.0, 3.0, (obstacles, 2)), rng.uniform(0, 1, obstacles)])
    velocities_o = rng.uniform(-moving_speed, moving_speed, (obstacles, 2))
    rate = max_rate(V_MAX, A_MAX, DT, float(np.hypot(*velocities_o.T).max(initial=0.0)))
    # Start in the safe set with every row satisfied at rest (the condition's premise).
    assume(clearances(positions, field) > MARGIN)
    _, offsets = obstacle_rows(positions, field, velocities_o, HULL, MARGIN, rate)
    assume(np.all(offsets <= 0.0))
    velocities = np.zeros((vessels, 2))
    history, feasible = [clearances(positions, field)], []
    targets = np.vstack([positions, field[:, :2]])[rng.integers(0, vessels + obstacles, vessels)]
    for k in range(steps):
        now = field.copy()
        now[:, :2] += k * DT * velocities_o
        if k % 50 == 0:
            pool = np.vstack([positions, now[:, :2]])
            targets = pool[rng.integers(0, len(pool), vessels)]
        heading = targets - positions
        nominal = 1.5 * V_MAX * heading / np.maximum(np.hypot(*heading.T), 1e-9)[:, None]
        result = filter_fleet(
            nominal, positions, velocities, now, velocities_o, HULL, MARGIN, rate, V_MAX, A_MAX, DT,
            split,
        )  # fmt: skip
        assert np.all(np.isfinite(result.command))
        velocities = confine(velocities, result.command, V_MAX, A_MAX, DT)
        positions = positions + DT * velocities
        now[:, :2] += DT * velocities_o
        history.append(clearances(positions, now))
        feasible.append(bool(np.all(result.feasible)))
    return np.array(history), np.array(feasible)


def assert_every_feasible_step_keeps_the_margin(history, feasible):
    """A step whose QPs were all feasible, from a safe state, keeps the margin."""
    safe_before = history[:-1] >= MARGIN - ROUNDING
    assert np.all(history[1:][feasible & safe_before] >= MARGIN - ROUNDING)


#: Random fleets among fixed obstacles.
FLEETS = {
    "seed": st.integers(0, 2**32 - 1),
    "vessels": st.integers(2, 7),
    "obstacles": st.integers(0, 6),
}


@pytest.mark.slow
@SETTINGS
@given(**FLEETS)
def test_fleet_among_fixed_obstacles_keeps_the_margin_at_every_step(seed, vessels, obstacles):
    history, feasible = run_scene(seed, vessels, obstacles, moving_speed=0.0)
    assert feasible.all()
    assert history.min() >= MARGIN - ROUNDING


@pytest.mark.slow
@SETTINGS
@given(seed=st.integers(0, 2**32 - 1), obstacles=st.integers(1, 6))
def test_one_vessel_among_crossing_obstacles_keeps_the_margin(seed, obstacles):
    history, feasible = run_scene(seed, 1, obstacles, moving_speed=0.35)
    assert feasible.all()
    assert history.min() >= MARGIN - ROUNDING


@pytest.mark.slow
@SETTINGS
@given(
    seed=st.integers(0, 2**32 - 1),
    vessels=st.integers(2, 6),
    obstacles=st.integers(1, 5),
)
def test_with_moving_obstacles_every_feasible_step_keeps_the_margin(seed, vessels, obstacles):
    # Moving obstacles can squeeze a vessel against another (the condition covers one row
    # at a time): then the QP is infeasible and reported, and only then may h drop below 0.
    history, feasible = run_scene(seed, vessels, obstacles, moving_speed=0.35)
    assert_every_feasible_step_keeps_the_margin(history, feasible)


@pytest.mark.slow
@SETTINGS
@given(**FLEETS)
def test_split_around_motion_every_feasible_step_keeps_the_margin(seed, vessels, obstacles):
    # The halves sum to the pair's row, so a step at which every vessel's QP is feasible
    # keeps every barrier; unlike the split around rest, a half can be infeasible in a
    # crowd (the vessel brakes), and only then may h drop.
    history, feasible = run_scene(seed, vessels, obstacles, moving_speed=0.0, split="motion")
    assert_every_feasible_step_keeps_the_margin(history, feasible)


def _pair_rows(p, q, vp, vq, rate):
    """Each vessel's half of the pair's row, split around motion."""
    limits = (V_MAX, A_MAX, DT)
    rows_p = vessel_rows(p, q[None], HULL, MARGIN, rate, moving=Motion(vp, vq[None], *limits))
    rows_q = vessel_rows(q, p[None], HULL, MARGIN, rate, moving=Motion(vq, vp[None], *limits))
    return rows_p, rows_q


def _box_extremes(normal, velocity):
    """``min`` and ``max`` of ``normal · u`` over the box of ``velocity``."""
    lower, upper = velocity_box(velocity, V_MAX, A_MAX, DT)
    corners = np.array([[x, y] for x in (lower[0], upper[0]) for y in (lower[1], upper[1])])
    values = corners @ normal
    return values.min(), values.max()


def test_split_around_motion_the_two_halves_are_the_pairs_row_and_each_can_be_met():
    rng = np.random.default_rng(23)
    rate = max_rate(V_MAX, A_MAX, DT)
    reach = 2 * HULL + MARGIN
    feasible_pairs = 0
    for _ in range(2000):
        p, q = rng.uniform(-1.5, 1.5, (2, 2))
        vp, vq = rng.uniform(-V_MAX, V_MAX, (2, 2))
        (np_, bp), (nq, bq) = _pair_rows(p, q, vp, vq, rate)
        d = p - q
        h = d @ d - reach * reach
        # The other's normal is this one's, negated; the offsets sum to the pair's, -α h
        # (the common term cancels exactly: both vessels compute it with opposite signs).
        np.testing.assert_array_equal(nq[0], -np_[0])
        assert bp[0] + bq[0] == pytest.approx(-rate * h, rel=1e-12, abs=1e-15)
        # Whenever some pair of box velocities meets the pair's row, each half can be met
        # from its own vessel's box.
        _, most_p = _box_extremes(np_[0], vp)
        least_q, _ = _box_extremes(np_[0], vq)
        if most_p - least_q >= -rate * h:
            feasible_pairs += 1
            assert most_p >= bp[0] - 1e-12
            assert -least_q >= bq[0] - 1e-12
    assert feasible_pairs > 1500


def test_split_around_motion_lets_vessels_sailing_together_keep_their_speed():
    rate = max_rate(V_MAX, A_MAX, DT)
    behind, ahead = np.array([0.0, 0.0]), np.array([0.0, 1.5])  # in line, 1.5 m apart
    cruise = np.array([0.0, 0.5])
    (normals, offsets), _ = _pair_rows(behind, ahead, cruise, cruise, rate)
    assert normals[0] @ cruise >= offsets[0]  # the cruise velocity meets the row
    # Split around rest, the vessel behind may close on the one ahead at α ψ / 2 at most.
    normals, offsets = vessel_rows(behind, ahead[None], HULL, MARGIN, rate)
    psi = (1.5**2 - (2 * HULL + MARGIN) ** 2) / (2 * 1.5)
    assert -offsets[0] / 3.0 == pytest.approx(rate * psi / 2, rel=1e-12)
    assert normals[0] @ cruise < offsets[0] and rate * psi / 2 < 0.2


def test_split_around_motion_rows_beyond_the_engagement_distance_never_bind():
    rate = max_rate(V_MAX, A_MAX, DT)
    safe = 2 * HULL + MARGIN
    reach = engagement_distance(
        rate, V_MAX, safe, share=0.5, obstacle_speed=math.sqrt(2) * A_MAX * DT
    )
    rng = np.random.default_rng(12)
    for _ in range(500):
        vp, vq = rng.uniform(-V_MAX, V_MAX, (2, 2))
        angle = rng.uniform(0, 2 * np.pi)
        q = (reach * (1 + 1e-9)) * np.array([math.cos(angle), math.sin(angle)])
        (normals, offsets), _ = _pair_rows(np.zeros(2), q, vp, vq, rate)
        least, _ = _box_extremes(normals[0], vp)
        assert least >= offsets[0]
