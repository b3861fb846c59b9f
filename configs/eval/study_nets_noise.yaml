# Issue 15's networks in low light, where the measurement is far from linear (gap 2 of
# docs/results/carmen_study.md): atm1-3 and seven_layer through the diffractive WFS at 10 and
# 30 photons per subaperture (0.2 e- read noise). L+A learns on each case's own noisy frames,
# so it is the best linear estimator of that measurement on the true profile. The networks
# and the linear MMSE of the noisy priors come from the command line
# (scripts/carmen_study.sh), each prior's on exactly the frames its network was trained on:
#   --network NAME=WEIGHTS        entry net_NAME
#   --linear-prior NAME=DATASET   entry linear_prior_NAME
#   --paired linear_prior_NAME    every entry against it too, on the same frames
name: study_nets_noise
frames: 2000
seed: 2012
cases:
  - {scenario: ../sim/atm1.yaml, name: atm1_10ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 10}}
  - {scenario: ../sim/atm2.yaml, name: atm2_10ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 10}}
  - {scenario: ../sim/atm3.yaml, name: atm3_10ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 10}}
  - {scenario: ../sim/seven_layer.yaml, name: seven_layer_10ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 10}}
  - {scenario: ../sim/atm1.yaml, name: atm1_30ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 30}}
  - {scenario: ../sim/atm2.yaml, name: atm2_30ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 30}}
  - {scenario: ../sim/atm3.yaml, name: atm3_30ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 30}}
  - {scenario: ../sim/seven_layer.yaml, name: seven_layer_30ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 30}}
reconstructors:
  la: {learn_frames: 10000, regularisation: 1e-6}
paired: [la]
