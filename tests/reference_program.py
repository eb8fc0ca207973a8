"""A straight-line transcription of the reference program, docs/method.md §9 (the oracle).

It shares no code with usv_drake on purpose, but for the elementary functions of
``usv_drake.model.ieee_math`` (checked against mpmath on their own): the project's Drake
diagram must agree with it at every step, and both must match the checkpoints the
reference program prints.
"""

import math

import numpy as np

from usv_drake.model import ieee_math

GOAL = np.array([12.0, 12.0])
OFFSETS = np.array([(-1.5, 1.5), (1.5, 1.5), (-3, 0), (-1.5, -1.5), (1.5, -1.5), (0, 0)], float)
INITIAL = np.array(
    [
        [-4, -1.5, 0],
        [-2, -2.5, np.pi / 4],
        [-6, -2.4, -np.pi / 4],
        [-2.5, -4, np.pi / 2],
        [-1, -4.5, -np.pi / 2],
        [-2.5, -3, 0],
    ]
)
OBSTACLES = np.array([(3, 2.3), (5, 4), (4, 8), (7, 5), (14, 16)], float)
ADJACENCY = np.array(
    [
        [0, 0, 0, 0, 0, 1],
        [0, 0, 0, 0, 0, 1],
        [1, 0, 0, 0, 0, 0],
        [0, 0, 0, 0, 0, 1],
        [0, 0, 0, 1, 0, 0],
        [0, 0, 0, 0, 0, 0],
    ],
    float,
)
LEADER = 5


def run(
    steps=1000,
    stop_at_goal=True,
    seed=5489,
    *,
    goal=GOAL,
    obstacles=OBSTACLES,
    adjacency=ADJACENCY,
    leader=LEADER,
    initial=INITIAL,
    offsets=OFFSETS,
):
    """Returns (positions (T, N, 2), velocities (T, N, 2), escape steps).

    The keywords replace the paper's inputs, as a user would edit the original program:
    another goal, other point obstacles, another graph with its leader (whose own row of
    the adjacency matrix is never read) and other initial poses and offsets.
    """
    kn, gamma, k0, beta, dmax, r = 0.2, 0.5, 1.0, 10.0, 2.0, 1.0
    vmax, amax, dt = 0.5, 0.5, 0.1
    n = len(initial)
    # Plain Python floats, one axis at a time: + - × / and √ round as IEEE says in any
    # code, so the result does not depend on how numpy vectorises. The transcendental
    # functions are usv_drake.model.ieee_math's, as the project's, so the bits are the same
    # on any CPU. Vectors are (x, y) tuples.
    goal = (float(goal[0]), float(goal[1]))
    obstacles = [(float(x), float(y)) for x, y in obstacles]
    offsets = [(float(x), float(y)) for x, y in offsets]
    links = [[(j, float(adjacency[i][j])) for j in range(n) if adjacency[i][j]] for i in range(n)]

    def confine(v, u):  # per axis: within a_max·Δt of v first, then within ±v_max
        x = min(max(u[0], v[0] - amax * dt), v[0] + amax * dt)
        y = min(max(u[1], v[1] - amax * dt), v[1] + amax * dt)
        return min(max(x, -vmax), vmax), min(max(y, -vmax), vmax)

    def norm(x, y):
        return math.sqrt(x * x + y * y)

    def repulse(p, points):
        # docs/method.md §9: Σ (1/d - 1/R) / d³ · (p - q), term by term, with d³ = d·d·d (numpy's
        # ** 3 is pow, which rounds differently in scalar and array code).
        fx = fy = 0.0
        for qx, qy in points:
            dx, dy = p[0] - qx, p[1] - qy
            d = norm(dx, dy)
            if d <= r:
                c = (1 / d - 1 / r) / (d * d * d)
                fx, fy = fx + c * dx, fy + c * dy
        return fx, fy

    def sat(s):
        length = norm(*s)
        if length == 0:
            return s
        m = min(length, dmax)
        return m * s[0] / length, m * s[1] / length

    rng = np.random.RandomState(seed)
    p = [(float(x), float(y)) for x, y, _ in initial]
    v = [(0.0, 0.0)] * n
    previous = p
    positions, velocities, escapes = [p], [v], []
    for k in range(steps):
        u = [None] * n
        tx, ty = goal[0] - p[leader][0], goal[1] - p[leader][1]
        dist = min(norm(tx, ty), dmax)
        th = ieee_math.atan2(ty, tx)
        fx, fy = repulse(p[leader], obstacles)
        u_leader = (
            kn * dist * ieee_math.cos(th) + beta * fx,
            kn * dist * ieee_math.sin(th) + beta * fy,
        )
        if dist > 1 and abs(u_leader[0]) <= 0.1 and abs(u_leader[1]) <= 0.1:
            u_leader = (-1 + 2 * rng.random_sample(), -1 + 2 * rng.random_sample())
            escapes.append(k + 1)
        u[leader] = u_leader
        for i in range(n):
            if i == leader:
                continue
            sx = sy = 0.0
            for j, a in links[i]:
                ex = (previous[j][0] - p[i][0]) - (offsets[j][0] - offsets[i][0])
                ey = (previous[j][1] - p[i][1]) - (offsets[j][1] - offsets[i][1])
                c = a * (2 - ieee_math.exp(-(ex * ex + ey * ey)))
                sx, sy = sx + c * ex, sy + c * ey
            satx, saty = sat((sx, sy))
            ideal = (k0 * v[leader][0] + gamma * satx, k0 * v[leader][1] + gamma * saty)
            others = [p[j] for j in range(n) if j != i] + obstacles
            cx, cy = confine(v[i], ideal)
            fx, fy = repulse(p[i], others)
            u[i] = (cx + beta * fx, cy + beta * fy)
        v = [confine(v[i], u[i]) for i in range(n)]
        previous, p = p, [(p[i][0] + dt * v[i][0], p[i][1] + dt * v[i][1]) for i in range(n)]
        positions.append(p)
        velocities.append(v)
        if stop_at_goal and norm(p[leader][0] - goal[0], p[leader][1] - goal[1]) < 0.5:
            break
    return np.array(positions), np.array(velocities), escapes
