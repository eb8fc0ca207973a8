# A generated 30-vessel scenario with a random obstacle field, for the equivalence test of
# the two fleet modes: a grid fleet on a tree topology crossing a dense field, with
# vessel-vessel avoidance, the leader's escape and lossy, delayed links all at work.
name: generated_30
goal: [30.0, 4.0]
generate:
  formation: {shape: grid, count: 30, spacing: 1.2, columns: 6, start: [0.0, 0.0]}
  topology: {kind: tree, branching: 2}
  obstacles: {count: 40, region: [4.0, -8.0, 26.0, 12.0], radius: [0.1, 0.7], seed: 7,
              clearance: 1.0}
sensing: {detection_range: 1.5, leader_sees_vessels: true}
communication: {delay_steps: 2, range: 6.0}
steps: 700
stop_at_goal: false
