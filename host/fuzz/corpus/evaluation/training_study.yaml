# CARMEN's quality against its training (issue: screens per altitude x optimiser): atm2 only,
# the network given with --weights; L+A and carmen_linear (300 screens per altitude) beside it.
name: training_study
frames: 1000
seed: 2020
cases:
  - ../sim/atm2.yaml
reconstructors:
  la: {learn_frames: 10000, regularisation: 1e-6}
  carmen_linear: {training: ../training/carmen_paper.yaml, frames_per_altitude: 300,
                  regularisation: 1e-6}
  carmen: {weights: ../../build/carmen/carmen_paper.json}
