# Imazu case 11 (MS in NTNU's COLAV simulator), written by
# tools/imazu_scenarios.py from usv_drake/data/colregs/imazu_cases.csv:
# every distance and speed times 0.05, so times and bearings are the full-size ones.
name: imazu11
description: >
  Imazu case 11: 2 target ship(s) against a six-vessel wedge sailing
  north at 0.5 m/s (10 m/s scaled by 0.05); the rule-following leader.
controller: colregs
generate:
  formation: {shape: wedge, count: 6, spacing: 1.5, start: [0.0, 0.0]}
  topology: {kind: star}
goal: [0, 753]
goal_tolerance: 1.0
obstacles:
  - {name: T1, position: [-350, 353], radius: 0.5, heading: 0.0, speed: 0.5}
  - {name: T2, position: [147.5, 40.5], radius: 0.5, heading: 2.015545842216601, speed: 0.5}
gains: {goal: 0.25, consensus: 0.5, leader_feedforward: 1.0, repulsion: 10.0,
        saturation_length: 2.0}
limits: {max_speed: 1.0, max_acceleration: 0.5}
sensing: {detection_range: 1.0, leader_sees_vessels: false, followers_see_vessels: true}
avoidance: {law: improved, gain: 1.0, exponent: 2.0, reference_length: 5.0}
escape: {strategy: none}
colregs: {length_scale: 0.05, cruise_speed: 0.5, horizon: 400.0, lookahead: 20.0}
hull_radius: 0.25
time_step: 0.1
steps: 10000
stop_at_goal: true
