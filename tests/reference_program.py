"""An independent, straight-line transcription of ALGORITHM.md §2 (the test oracle).

It shares no code with usv_drake on purpose: the project's Drake diagram must agree with it
at every step, and both must match the checkpoints printed in ALGORITHM.md.
"""

import numpy as np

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


def run(steps=1000, stop_at_goal=True, seed=5489):
    """Returns (positions (T, 6, 2), velocities (T, 6, 2), escape steps)."""
    kn, gamma, k0, beta, dmax, r = 0.2, 0.5, 1.0, 10.0, 2.0, 1.0
    vmax, amax, dt = 0.5, 0.5, 0.1
    n = len(INITIAL)

    def confine(v, u):
        u = np.clip(u, v - amax * dt, v + amax * dt)
        return np.clip(u, -vmax, vmax)

    def repulse(p, points):
        force = np.zeros(2)
        for q in points:
            d = np.linalg.norm(p - q)
            if d <= r:
                force += (1 / d - 1 / r) / d**3 * (p - q)
        return force

    def sat(s):
        length = np.linalg.norm(s)
        return s if length == 0 else min(length, dmax) * s / length

    rng = np.random.RandomState(seed)
    p = INITIAL[:, :2].copy()
    v = np.zeros((n, 2))
    previous = p.copy()
    positions, velocities, escapes = [p.copy()], [v.copy()], []
    for k in range(steps):
        u = np.zeros((n, 2))
        to_goal = GOAL - p[LEADER]
        dist = min(np.linalg.norm(to_goal), dmax)
        th = np.arctan2(to_goal[1], to_goal[0])
        u_leader = kn * dist * np.array([np.cos(th), np.sin(th)]) + beta * repulse(
            p[LEADER], OBSTACLES
        )
        if dist > 1 and abs(u_leader[0]) <= 0.1 and abs(u_leader[1]) <= 0.1:
            u_leader = np.array([-1 + 2 * rng.random_sample(), -1 + 2 * rng.random_sample()])
            escapes.append(k + 1)
        u[LEADER] = u_leader
        for i in range(n):
            if i == LEADER:
                continue
            s = np.zeros(2)
            for j in range(n):
                if ADJACENCY[i, j]:
                    e = (previous[j] - p[i]) - (OFFSETS[j] - OFFSETS[i])
                    s += ADJACENCY[i, j] * (2 - np.exp(-(e @ e))) * e
            ideal = k0 * v[LEADER] + gamma * sat(s)
            others = [p[j] for j in range(n) if j != i] + list(OBSTACLES)
            u[i] = confine(v[i], ideal) + beta * repulse(p[i], others)
        v = np.array([confine(v[i], u[i]) for i in range(n)])
        previous, p = p, p + dt * v
        positions.append(p.copy())
        velocities.append(v.copy())
        if stop_at_goal and np.linalg.norm(p[LEADER] - GOAL) < 0.5:
            break
    return np.array(positions), np.array(velocities), escapes
