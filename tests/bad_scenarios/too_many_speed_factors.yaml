# expect: colregs.speed_factors: 
name: bad_example
vessels:
  - {name: flagship, pose: [0.0, 0.0, 0.0], offset: [0.0, 0.0]}
  - {name: port, pose: [-1.5, 1.5, 0.0], offset: [-1.5, 1.5]}
  - {name: starboard, pose: [-1.5, -1.5, 0.0], offset: [-1.5, -1.5]}
adjacency:
  - [0, 0, 0]
  - [1, 0, 0]
  - [1, 0, 0]
goal: [10.0, 0.0]
obstacles:
  - {position: [5.0, 0.8], radius: 0.5}
gains: {goal: 0.2, consensus: 0.5, leader_feedforward: 1.0, repulsion: 10.0, saturation_length: 2.0}
limits: {max_speed: 0.5, max_acceleration: 0.5}
sensing: {detection_range: 1.0}
avoidance: {law: traditional, gain: 1.0}
escape: {strategy: random_kick}
communication: {delay_steps: 1}
time_step: 0.1
steps: 300
seed: 5489
colregs: {speed_factors: [1.0, 0.5, 0.4, 0.3, 0.2, 0.1, 0.9, 0.8, 0.7, 0.6, 0.55, 0.45, 0.35, 0.25, 0.15, 0.05, 0.95, 0.85, 0.75, 0.65, 0.52, 0.42, 0.32, 0.22, 0.12, 0.02, 0.92, 0.82, 0.72, 0.62, 0.51, 0.41, 0.31, 0.21, 0.11, 0.01, 0.91, 0.81, 0.71, 0.61, 0.53, 0.43, 0.33, 0.23, 0.13, 0.03, 0.93, 0.83, 0.73, 0.63, 0.54, 0.44, 0.34, 0.24, 0.14, 0.04, 0.94, 0.84, 0.74, 0.64, 0.56, 0.46, 0.36, 0.26, 0.16]}
