# expect: obstacles[0].weight: is not a known key; known keys: name, position, radius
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
  - {position: [5.0, 0.8], radius: 0.5, weight: 2}
gains: {goal: 0.2, consensus: 0.5, leader_feedforward: 1.0, repulsion: 10.0, saturation_length: 2.0}
limits: {max_speed: 0.5, max_acceleration: 0.5}
sensing: {detection_range: 1.0}
avoidance: {law: traditional, gain: 1.0}
escape: {strategy: random_kick}
communication: {delay_steps: 1}
time_step: 0.1
steps: 300
seed: 5489
