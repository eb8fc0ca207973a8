# A small sweep for the tests: the paper's reference scenario, 300 steps, varying the
# consensus gain on a grid and the repulsion gain at random; one run is made to fail.
base: ../../scenarios/paper_reference.yaml
set: [steps=300, stop_at_goal=false]
grid:
  gains.consensus: [0.3, 0.5, 0.8]
  communication.delay_steps: [1, 0, 2]   # 0 is invalid: those runs fail
random:
  samples: 2
  seed: 42
  parameters:
    gains.repulsion: {uniform: [5.0, 15.0]}
