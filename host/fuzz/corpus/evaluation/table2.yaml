# The paper's table 2: atm1-3, noiseless (geometric slopes), CARMEN unchanged between cases,
# LS optimised and L+A learned per case on calibration runs of the same atmosphere with
# different phase maps; and the three run in sequence (fig. 4: frames pooled).
name: table2
frames: 1000
seed: 2012
cases:
  - ../sim/atm1.yaml
  - ../sim/atm2.yaml
  - ../sim/atm3.yaml
combined:
  - {name: sequence, cases: [atm1, atm2, atm3]}
reconstructors:
  ls: {calibration_frames: 3000, altitude_sets: [[0], [0, 4000], [0, 8000], [0, 12000],
                                                 [0, 4000, 12000]],
       pitches_m: [0.6, 0.42], conditionings: [1e-4, 1e-3, 1e-2, 1e-1]}
  la: {learn_frames: 10000, regularisation: 1e-6,
       convergence_frames: [300, 1000, 3000, 10000, 30000]}
  carmen_linear: {training: ../training/carmen_paper.yaml, frames_per_altitude: 300,
                  regularisation: 1e-6}
  carmen: {weights: ../../build/carmen/carmen_paper.json}
