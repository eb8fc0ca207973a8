# Figure 4 of the paper: one obstacle dead on the line from the leader's start to the goal.
name: trap_colinear
description: >
  The paper's fleet; a 1 m obstacle sits exactly on the leader's straight line to the goal, where the traditional field's repulsion is opposite to the attraction.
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
goal: [17.5, -3.0]
goal_tolerance: 0.5
obstacles:
  - {position: [7.5, -3.0], radius: 1.0}
gains: {goal: 0.2, consensus: 0.5, leader_feedforward: 1.0, repulsion: 10.0,
        saturation_length: 2.0}
limits: {max_speed: 0.5, max_acceleration: 0.5}
# The leader ignores the followers (as the reference program does) so that the trap is
# exactly symmetric: only the obstacles act on it.
sensing: {detection_range: 1.0, leader_sees_vessels: false, followers_see_vessels: true}
avoidance: {law: improved, gain: 1.0, exponent: 2.0, reference_length: 5.0}
escape: {strategy: tangent, stall_speed: 0.1, min_goal_distance: 1.0}
communication: {delay_steps: 1}
hull_radius: 0.25
time_step: 0.1
steps: 1500
stop_at_goal: true
seed: 5489
