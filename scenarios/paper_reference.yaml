# The reference program of the paper (docs/method.md §9), reproduced to floating-point
# precision: six vessels, vessel 6 leads, point obstacles, traditional repulsion with
# k = 1 and rho0 = R, and the random-kick escape seeded as the original (MT19937, 5489).
name: paper_reference
description: >
  The paper's reference MATLAB program: leader usv_6 sails from (-2.5, -3) to (12, 12)
  past five point obstacles; followers keep their slots by consensus (Eq. 25 topology).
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
  - {position: [3.0, 2.3]}
  - {position: [5.0, 4.0]}
  - {position: [4.0, 8.0]}
  - {position: [7.0, 5.0]}
  - {position: [14.0, 16.0]}
gains: {goal: 0.2, consensus: 0.5, leader_feedforward: 1.0, repulsion: 10.0,
        saturation_length: 2.0}
limits: {max_speed: 0.5, max_acceleration: 0.5}
sensing: {detection_range: 1.0, leader_sees_vessels: false, followers_see_vessels: true}
avoidance: {law: traditional, gain: 1.0}
escape: {strategy: random_kick, stall_speed: 0.1, min_goal_distance: 1.0}
communication: {delay_steps: 1}
time_step: 0.1
steps: 1000
stop_at_goal: true
seed: 5489
