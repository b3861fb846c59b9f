# CARMEN's quality against its training (issue: screens per altitude x optimiser): atm2 only,
# the network given with --weights; L+A and carmen_linear (300 screens per altitude) beside it.
name: training_study
frames: 1000
seed: 2020
cases:
  - ../sim/atm