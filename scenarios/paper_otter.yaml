# The paper's scenario sailed by Otter USVs (Fossen's model reduced to 3 DOF, 2 m long,
# 80 kg) with an autopilot each. Geometry is the reference program's scaled by 8 (offsets
# 12 m, obstacles 8x as far apart, detection range 8 m: the Otter's 5 m turning circle must
# fit inside it as the point vessel's 0.5 m does inside 1 m); speeds by 3 (1.5 m/s per
# axis, about the Otter's cruise speed), so times scale by 8/3 and the gains with them
# (K_N and gamma x 3/8, repulsion gain k x 3 * 8^3 = 1536, stall speed x 3). The formation
# law's acceleration limit is lifted: the hull's own inertia limits it.
name: paper_otter
description: >
  The paper's reference scenario at the Otter's scale: leader usv_6 sails from (-20, -24)
  to (96, 96) past five obstacles; followers keep their slots by consensus (Eq. 25).
plant: otter
vessels:
  - {name: usv_1, pose: [-32.0, -12.0, 0.0], offset: [-12.0, 12.0]}
  - {name: usv_2, pose: [-16.0, -20.0, 0.7853981633974483], offset: [12.0, 12.0]}
  - {name: usv_3, pose: [-48.0, -19.2, -0.7853981633974483], offset: [-24.0, 0.0]}
  - {name: usv_4, pose: [-20.0, -32.0, 1.5707963267948966], offset: [-12.0, -12.0]}
  - {name: usv_5, pose: [-8.0, -36.0, -1.5707963267948966], offset: [12.0, -12.0]}
  - {name: usv_6, pose: [-20.0, -24.0, 0.0], offset: [0.0, 0.0]}
adjacency:
  - [0, 0, 0, 0, 0, 1]
  - [0, 0, 0, 0, 0, 1]
  - [1, 0, 0, 0, 0, 0]
  - [0, 0, 0, 0, 0, 1]
  - [0, 0, 0, 1, 0, 0]
  - [0, 0, 0, 0, 0, 0]
goal: [96.0, 96.0]
goal_tolerance: 4.0
obstacles:
  - {position: [24.0, 18.4]}
  - {position: [40.0, 32.0]}
  - {position: [32.0, 64.0]}
  - {position: [56.0, 40.0]}
  - {position: [112.0, 128.0]}
gains: {goal: 0.075, consensus: 0.1875, leader_feedforward: 1.0, repulsion: 10.0,
        saturation_length: 16.0}
limits: {max_speed: 1.5, max_acceleration: 10.0}
sensing: {detection_range: 8.0, leader_sees_vessels: false, followers_see_vessels: true}
avoidance: {law: traditional, gain: 1536.0}
escape: {strategy: random_kick, stall_speed: 0.3, min_goal_distance: 8.0}
communication: {delay_steps: 1}
hull_radius: 1.14
time_step: 0.1
steps: 3000
stop_at_goal: true
seed: 5489
