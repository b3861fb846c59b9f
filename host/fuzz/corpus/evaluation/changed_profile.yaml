# The case the paper argues from but does not tabulate: LS and L+A calibrated on atm1 and
# applied unchanged to atm2 and atm3 (the profile changed since calibration), beside the same
# unchanged CARMEN.
name: changed_profile
frames: 1000
seed: 2013
cases:
  - ../sim/atm1.yaml
  - {scenario: ../sim/atm2.yaml, calibrate_on: ../sim/atm1.yaml}
  - {scenario: ../sim/atm3.yaml, calibrate_on: ../sim/atm1.yaml}
reconstructors:
  ls: {calibration_frames: 3000, altitude_sets: [[0], [0, 4000], [0, 8000], [0, 12000],
                                                 [0, 4000, 12000]],
       pitches_m: [0.6, 0.42], conditionings: [1e-4, 1e-3, 1e-2, 1e-1]}
  la: {learn_frames: 10000, regularisation: 1e-6}
  carmen_linear: {training: ../training/carmen_paper.yaml, frames_per_altitude: 300,
                  regularisation: 1e-6}
  carmen: {weights: ../../build/carmen/carmen_paper.json}
