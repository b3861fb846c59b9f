# The seven-layer profile (paper, fig. 8; our choice of the profile, configs/atmosphere/).
name: seven_layer
frames: 1000
seed: 2019
cases:
  - ../sim/seven_layer.yaml
reconstructors:
  ls: {calibration_frames: 3000, altitude_sets: [[0], [0, 4000], [0, 8000], [0, 12000],
                                                 [0, 4000, 12000]],
       pitches_m: [0.6, 0.42], conditionings: [1e-4, 1e-3, 1e-2, 1e-1]}
  la: {learn_frames: 10000, regularisation: 1e-6}
  carmen_linear: {training: ../training/carmen_paper.yaml, frames_per_altitude: 300,
                  regularisation: 1e-6}
  carmen: {weights: ../../build/carmen/carmen_paper.json}
