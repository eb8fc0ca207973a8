# The paper's fleet and route with two vessels crossing it: one on a straight course,
# one patrolling between two waypoints. Sensors, laws and metrics see them where they are.
name: crossing_traffic
description: >
  The paper's fleet sails from the reference start to (12, 12) past the five point obstacles while one vessel crosses its route at 0.49 m/s and another patrols across it at 0.3 m/s; improved law, tangent escape.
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
  - {position: [3, 2.3]}
  - {position: [5, 4]}
  - {position: [4, 8]}
  - {position: [7, 5]}
  - {position: [14, 16]}
  # A vessel-sized obstacle crossing the route from the south-east, meeting the fleet near (5.8, 2.3).
  - {position: [10.0, -2.0], radius: 0.25, velocity: [-0.35, 0.35]}
  # A patrol between (2, 10) and (10, 4) and back, across the route near the goal.
  - {position: [2.0, 10.0], radius: 0.25, waypoints: [[10.0, 4.0]], speed: 0.3, cyclic: true}
gains: {goal: 0.2, consensus: 0.5, leader_feedforward: 1.0, repulsion: 10.0,
        saturation_length: 2.0}
limits: {max_speed: 0.5, max_acceleration: 0.5}
# The paper (Eq. 22-23): every vessel's sensor reports other vessels too, the leader's included.
sensing: {detection_range: 1.0, leader_sees_vessels: true, followers_see_vessels: true}
# The paper's improved field (Eq. 20-21), n = 2, with the goal distance measured in units
# of rho_ref = 5 m, and the deterministic tangent escape for the leader and the followers.
avoidance: {law: improved, gain: 1.0, exponent: 2.0, reference_length: 5.0}
escape: {strategy: tangent, stall_speed: 0.1, min_goal_distance: 1.0}
communication: {delay_steps: 1}
hull_radius: 0.25
time_step: 0.1
steps: 1500
stop_at_goal: true
seed: 5489
