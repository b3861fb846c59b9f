# The seven-layer profile (paper, fig. 8; our choice of the profile, configs/atmosphere/).
name: seven_layer
frames: 1000
seed: 2019
cases:
  - ../sim/seven_layer.yaml
reconstructors:
  ls: {calibration_frames: 3000, altitude_sets: [[0], [0, 4000], [0, 8000], [0, 12000],
                                                 [