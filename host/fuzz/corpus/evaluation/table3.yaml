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
  ls: {calibration_frames: 3000, altitude_sets: [[0], [0, 5000], [0, 10000], [0, 15000]],
       pitches_m: [0.6, 0.42], conditionings: [1e-4, 1e-3, 1e-2, 1e-1]}
  la: {learn_frames: 10000, regularisation: 1e-6}
  carmen_linear: {training: ../training/carmen_paper.yaml, frames_per_altitude: 300,
                  regularisation: 1e-6}
  carmen: {weights: ../../build/carmen/carmen_paper.json}
