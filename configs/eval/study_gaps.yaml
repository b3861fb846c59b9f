# Issue 15's first gap, measured before any network is trained: how far the best linear
# estimator learned on a training prior (the linear MMSE on that prior, linear_prior_<name>)
# stays from L+A learned on the true profile, on the same test frames (paired errors).
# Noiseless geometric slopes: for one known Gaussian profile E[z | s] is linear, so `la`
# (30,000 learn frames of the case itself) is the optimal estimator up to its finite-sample
# error; what a network could win on a prior is at most linear_prior_<prior> - la.
# Priors: the paper's single layer at 155 altitudes (carmen_linear's set), ground plus one
# layer anywhere (prior_ground_moving) and 2-7 random layers (prior_multi); and LS beside them.
# The test profiles: atm1-3, the seven-layer profile (inside the priors' support, none of
# their draws) and six profiles from outside every prior (configs/sim/study_outside.yaml).
name: study_gaps
frames: 2000
seed: 2012
cases:
  - ../sim/atm1.yaml
  - ../sim/atm2.yaml
  - ../sim/atm3.yaml
  - ../sim/seven_layer.yaml
  - {scenario: ../sim/study_outside.yaml, each_case: true}
reconstructors:
  ls: {calibration_frames: 3000, altitude_sets: [[0], [0, 4000], [0, 8000], [0, 12000],
                                                 [0, 4000, 12000]],
       pitches_m: [0.6, 0.42], conditionings: [1e-4, 1e-3, 1e-2, 1e-1]}
  la: {learn_frames: 30000, regularisation: 1e-6, convergence_frames: [10000]}
  linear_prior:
    - {name: single, training: ../training/carmen_paper.yaml, frames_per_case: 300}
    - {name: ground_moving, training: ../training/prior_ground_moving.yaml}
    - {name: multi, training: ../training/prior_multi.yaml}
paired: [la]
