# L0 sweep on atm2 (paper, fig. 9b): 2 m (D/2) to 100 m; CARMEN trained at 30 m only.
name: L0_sweep
frames: 500
seed: 2018
cases:
  - {scenario: ../sim/atm2.yaml, name: atm2_L0_2, set: {atmosphere.L0_m: 2}}
  - {scenario: ../sim/atm2.yaml, name: atm2_L0_5, set: {atmosphere.L0_m: 5}}
  - {scenario: ../sim/atm2.yaml, name: atm2_L0_10, set: {atmosphere.L0_m: 10}}
  - {scenario: ../sim/atm2.yaml, name: atm2_L0_30, set: {atmosphere.L0_m: 30}}
  - {scenario: ../sim/atm2.yaml, name: atm2_L0_100, set: {atmosphere.L0_m: 100}}
reconstructors:
  ls: {calibration_frames: 2000, altitude_sets: [[0], [0, 4000], [0, 8000], [0, 12000],
                                                 [0, 4000, 12000]],
       pitches_m: [0.6, 0.42], conditionings: [1e-4, 1e-3, 1e-2, 1e-1]}
  la: {learn_frames: 5000, regularisation: 1e-6}
  carmen_linear: {training: ../training/carmen_paper.yaml, frames_per_altitude: 300,
                  regularisation: 1e-6}
  carmen: {weights: ../../build/carmen/carmen_paper.json}
