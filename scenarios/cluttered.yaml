# A cluttered field: 18 obstacles of four radii drawn once (usv_drake.obstacle_fields,
# seed 15) along the paper's route, at least 1.6 m apart and clear of starts and slots.
name: cluttered
description: >
  The paper's fleet crosses a field of 18 obstacles of radii 0.3-1.5 m to (12, 12).
vessels:
  - {name: usv_1, pose: [-4.0, -1.5, 0.0], offset: [-1.5, 1.5]}
  - {name: usv_2, pose: [-2.0, -2.5, 0.7853981633974483], offset: [1.5, 1.5]}
  - {name: usv_3, pose: [-6.0, -2.4, -0.7853981633974483], offset: [-3.0, 0.0]}
  - {name: usv_4, pose: [-2.5, -4.0, 1.5707963267948966], offset: [-1.5, -1.5]}
  - {name: usv_5, pose: [-1.0, -4.5, -1.5707963267948966], offset: [1.5, -1.5]}
  - {name: usv_6, pose: [-2.5, -3.0, 0.0], offset: [0.0, 0.0]}
# A[i][j] = 1: vessel i receives vessel j's state. 1, 2 and 4 listen to the leader,
# 3 listens to 1, 5 listens to 4 (paper Eq. 25).
adjacency:
  - [0, 0, 0, 0, 0, 1]
  - [0, 0, 0, 0, 0, 1]
  - [1, 0, 0, 0, 0, 0]
  - [0, 0, 0, 0, 0, 1]
  - [0, 0, 0, 1, 0, 0]
  - [0, 0, 0, 0, 0, 0]
goal: [12.0, 12.0]
goal_tolerance: 0.5
obstacles:
  - {position: [10.90, 7.72], radius: 1.5}
  - {position: [-0.66, 8.49], radius: 0.3}
  - {position: [16.00, 6.44], radius: 1.5}
  - {position: [5.85, 0.24], radius: 1.5}
  - {position: [1.86, 3.28], radius: 1.5}
  - {position: [11.53, 2.96], radius: 0.3}
  - {position: [-2.46, -0.46], radius: 0.6}
  - {position: [5.97, 14.09], radius: 0.3}
  - {position: [2.62, 9.01], radius: 1.0}
  - {position: [0.69, -5.53], radius: 0.6}
  - {position: [10.58, 0.80], radius: 0.3}
  - {position: [1.62, -1.21], radius: 0.6}
  - {position: [-4.47, 3.99], radius: 0.3}
  - {position: [6.01, 6.97], radius: 0.3}
  - {position: [6.63, 4.38], radius: 0.6}
  - {position: [6.22, 9.93], radius: 0.3}
  - {position: [4.03, -6.12], radius: 0.3}
  - {position: [4.29, -3.89], radius: 0.3}
gains: {goal: 0.2, consensus: 0.5, leader_feedforward: 1.0, repulsion: 10.0,
        saturation_length: 2.0}
limits: {max_speed: 0.5, max_acceleration: 0.5}
# The paper (Eq. 22-23): every vessel's sensor reports other vessels too, the leader's included.
sensing: {detection_range: 1.0, leader_sees_vessels: true, followers_see_vessels: true}
# The paper's improved field (Eq. 20-21), n = 2, with the goal distance measured in units
# of rho_ref = 5 m, and the boundary escape (it follows a wall until it is closer to its
# target than where it met it) for the leader and the followers. With the tangent escape
# whether the leader gets through is decided by the last bits of the arithmetic: nudged
# by a few nanometres at the start it arrives in some runs and stays trapped in others.
avoidance: {law: improved, gain: 1.0, exponent: 2.0, reference_length: 5.0}
escape: {strategy: boundary, stall_speed: 0.1, min_goal_distance: 1.0}
communication: {delay_steps: 1}
hull_radius: 0.25
time_step: 0.1
steps: 1500
stop_at_goal: true
seed: 5489
