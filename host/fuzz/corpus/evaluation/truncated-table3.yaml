# The paper's table 3: two layers, 50% at the ground and 50% at 5, 10 or 15 km; LS and L+A
# reconfigured per case, CARMEN unchanged.
name: table3
frames: 1000
seed: 2014
cases:
  - ../sim/extreme_5km.yaml
  - ../sim/extreme_10km.yaml
  - ../sim/extreme_15km.yaml
reconstructors:
  ls: {calibration_frames: 3000, altitude_sets: [[0], [0,