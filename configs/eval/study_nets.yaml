# Issue 15's networks against the linear baselines, on profiles no training set contains:
# atm1-3 and seven_layer (inside the multi-layer prior's support), the two-layer profile of the
# stale study at 8 km and with its layer moved to 9 km since L+A's calibration (L+A stale), and
# the six profiles from outside every prior. The networks and the priors' linear MMSE come from
# the command line (scripts/carmen_study.sh), so that each prior's linear estimator learns on
# exactly the frames its network was trained on:
#   --network NAME=WEIGHTS        entry net_NAME
#   --linear-prior NAME=DATASET   entry linear_prior_NAME
#   --paired linear_prior_NAME    every entry against it too, on the same frames
name: study_nets
frames: 2000
seed: 2012
cases:
  - ../sim/atm1.yaml
  - ../sim/atm2.yaml
  - ../sim/atm3.yaml
  - ../sim/seven_layer.yaml
  - ../sim/study_two_layer.yaml
  - {scenario: ../sim/study_two_layer.yaml, name: moved_1000_stale,
     set: {atmosphere.layers.1.altitude_m: 9000}, calibrate_on: ../sim/study_two_layer.yaml}
  - {scenario: ../sim/study_outside.yaml, each_case: true}
reconstructors:
  la: {learn_frames: 10000, regularisation: 1e-6}
paired: [la]
