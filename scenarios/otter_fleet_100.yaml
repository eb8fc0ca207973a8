# A hundred Otter USVs (Fossen's 3-DOF model with an autopilot each) in a filled wedge,
# 12 m between neighbours, sail through a random field of obstacles in a 0.3 m/s cross
# current. Each follower listens to the three nearest vessels ahead of it in the
# formation. Vectorised fleet mode: one array system for the hulls, one for the
# autopilots, one for the environment. Gains and limits are those of paper_otter.yaml, but a slower leader (K_N = 0.05) that the wedge's tail can keep up with.
name: otter_fleet_100
description: >
  100-Otter wedge led by usv_1 from (0, 0) toward (100, 0) through 12 random obstacles
  (radius 1-2 m, seed 7) scattered over x in [30, 70], y in [-100, 100], in a 0.3 m/s
  current setting toward +y.
plant: otter
goal: [100.0, 0.0]
goal_tolerance: 4.0
generate:
  formation: {shape: wedge, count: 100, spacing: 12.0, start: [0.0, 0.0]}
  topology: {kind: knn, neighbours: 3}
  obstacles: {count: 12, region: [30.0, -100.0, 70.0, 100.0], radius: [1.0, 2.0], seed: 7,
              clearance: 6.0}
environment:
  current: {speed: 0.3, direction: 1.5707963267948966}
gains: {goal: 0.05, consensus: 0.1875, leader_feedforward: 1.0, repulsion: 10.0,
        saturation_length: 16.0}
limits: {max_speed: 1.5, max_acceleration: 10.0}
sensing: {detection_range: 8.0, leader_sees_vessels: false, followers_see_vessels: true}
avoidance: {law: traditional, gain: 1536.0}
escape: {strategy: random_kick, stall_speed: 0.3, min_goal_distance: 8.0}
hull_radius: 1.14
fleet_mode: vectorized
time_step: 0.1
steps: 1000
stop_at_goal: true
seed: 5489
