# The paper's scenario at the Otter's scale (paper_otter.yaml) in a sea: a JONSWAP sea of
# significant height 0.3 m and peak period 3 s (w0 sqrt(Hs) = 1.15, a young wind sea, near
# MSS's recommended 1.25-1.75), travelling toward 137 degrees, so it meets the fleet's
# north-east course on its starboard beam, spread cos-2s over 5 directions, 80 frequencies
# (400 components), seed 23. The Otters feel its first-order loads and mean drift in surge,
# sway and yaw (docs/waves.md); `usv-drake study sea-state` sails it at several heights.
name: otter_waves
description: >
  The paper's reference scenario at the Otter's scale in a 0.3 m sea on the fleet's
  starboard beam: leader usv_6 sails from (-20, -24) to (96, 96) past five obstacles;
  followers keep their slots by consensus (Eq. 25) while the waves push and turn them.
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
fleet_mode: vectorized
environment:
  waves:
    spectrum: jonswap
    hs: 0.3
    peak_period: 3.0
    gamma: 3.3
    direction: 2.4
    spreading: cos2s
    directions: 5
    frequencies: 80
    seed: 23
