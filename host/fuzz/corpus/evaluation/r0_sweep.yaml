# r0 sweep on atm2 (paper, fig. 9a): 0.05 to 0.25 m at 500 nm; CARMEN trained at 0.12 m only.
name: r0_sweep
frames: 500
seed: 2017
cases:
  - {scenario: ../sim/atm2.yaml, name: atm2_r0_0.05, set: {atmosphere.r0_m: 0.05}}
  - {scenario: ../sim/atm2.yaml, name: atm2_r0_0.08, set: {atmosphere.r0_m: 0.08}}
  - {scenario: ../sim/atm2.yaml, name: atm2_r0_0.12, set: {atmosphere.r0_m: 0.12}}
  - {scenario: ../sim/atm2.yaml, name: atm2_r0_0.18, set: {atmosphere.r0_m: 0.18}}
  - {scenario: ../sim/atm2.yaml, name: atm2_r0_0.25, set: {atmosphere.r0_m: 0.25}}
reconstructors:
  ls: {calibration_frames: 2000, altitude_sets: [[0], [0, 4000], [0, 8000], [0, 12000],
                                                 [0, 4000, 12000]],
       pitches_m: [0.6, 0.42], conditionings: [1e-4, 1e-3, 1e-2, 1e-1]}
  la: {learn_frames: 5000, regularisation: 1e-6}
  carmen_linear: {training: ../training/carmen_paper.yaml, frames_per_altitude: 300,
                  regularisation: 1e-6}
  carmen: {weights: ../../build/carmen/carmen_paper.json}
