# A thousand vessels in a filled wedge (a triangular lattice, 2 m between neighbours)
# sail through a random field of circular obstacles. Each follower listens to the three
# nearest vessels ahead of it in the formation. Vectorised fleet mode: six array systems
# instead of some five thousand per-vessel systems.
name: wedge_1000
description: >
  1000-vessel wedge led by usv_1 from (0, 0) to (70, 0) through 70 random obstacles
  (radius 0.2-0.6 m, seed 11) scattered over x in [8, 30], y in [-50, 50].
goal: [70.0, 0.0]
generate:
  formation: {shape: wedge, count: 1000, spacing: 2.0, start: [0.0, 0.0]}
  topology: {kind: knn, neighbours: 3}
  obstacles: {count: 70, region: [8.0, -50.0, 30.0, 50.0], radius: [0.2, 0.6], seed: 11,
              clearance: 1.5}
fleet_mode: vectorized
steps: 2000
stop_at_goal: true
seed: 5489
