# A generated 36-vessel scenario with a random obstacle field and the tangent escape, for
# the equivalence test of the two fleet modes: a wedge on a nearest-neighbour topology
# through a dense field with the improved law, where many followers stall behind
# obstacles and slide round them (several at once), over lossy, delayed links.
name: generated_tangent_36
goal: [40.0, 0.0]
generate:
  formation: {shape: wedge, count: 36, spacing: 1.5, start: [0.0, 0.0]}
  topology: {kind: knn, neighbours: 3}
  obstacles: {count: 45, region: [4.0, -12.0, 30.0, 12.0], radius: [0.2, 0.8], seed: 23,
              clearance: 1.0}
gains: {goal: 0.2, consensus: 0.5, leader_feedforward: 1.0, repulsion: 10.0,
        saturation_length: 2.0}
limits: {max_speed: 0.5, max_acceleration: 0.5}
sensing: {detection_range: 1.2, leader_sees_vessels: true, followers_see_vessels: true}
avoidance: {law: improved, gain: 1.0, exponent: 2.0, reference_length: 5.0}
escape: {strategy: tangent, stall_speed: 0.1, min_goal_distance: 1.0}
communication: {delay_steps: 2, range: 7.0}
steps: 700
stop_at_goal: false
