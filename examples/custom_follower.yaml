# The paper's reference scenario (scenarios/paper_reference.yaml) sailed by followers of
# your own: the controller pair is named by import path, module custom_follower (the file
# next to this one, loaded as a plug-in with --plugin: a scenario never imports code) and
# its attribute SLOT_TRACKING.
#   usv-drake run examples/custom_follower.yaml --plugin examples/custom_follower.py \
#     --out out/custom_follower
name: custom_follower
description: >
  paper_reference with the paper's leader and followers that steer straight for their
  slots beside the leader (examples/custom_follower.py).
controller: custom_follower:SLOT_TRACKING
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
