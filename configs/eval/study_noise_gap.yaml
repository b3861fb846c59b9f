# Issue 15's second gap: what non-linear measurement costs the best linear estimator, on the
# same truth frames. L+A is learned per case on the case's own WFS model and noise (learn: case),
# so on each case it is the best linear estimator of that measurement; the geometric case's L+A
# is the noiseless optimum of gap 1. Every case of one profile shares its test frames (the same
# atmosphere and seed: a frame's truth does not depend on the WFS), so the differences are
# paired (paired_across):
#   diffraction_<p>  the diffractive WFS without noise (thresholded CoG of the spots) minus the
#                    geometric slopes;
#   noise_<p>_<n>ph  the diffractive WFS at n photons per subaperture (0.2 e- read noise) minus
#                    the noiseless diffractive WFS.
# atm1-3 and seven_layer at 10, 100 and 1000 photons; atm2 also at 3, 30 and 300.
name: study_noise_gap
frames: 1000
seed: 2012
cases:
  - ../sim/atm1.yaml
  - {scenario: ../sim/atm1.yaml, name: atm1_diffractive, set: {wfs.model: diffractive}}
  - {scenario: ../sim/atm1.yaml, name: atm1_10ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 10}}
  - {scenario: ../sim/atm1.yaml, name: atm1_100ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 100}}
  - {scenario: ../sim/atm1.yaml, name: atm1_1000ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 1000}}
  - ../sim/atm2.yaml
  - {scenario: ../sim/atm2.yaml, name: atm2_diffractive, set: {wfs.model: diffractive}}
  - {scenario: ../sim/atm2.yaml, name: atm2_3ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 3}}
  - {scenario: ../sim/atm2.yaml, name: atm2_10ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 10}}
  - {scenario: ../sim/atm2.yaml, name: atm2_30ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 30}}
  - {scenario: ../sim/atm2.yaml, name: atm2_100ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 100}}
  - {scenario: ../sim/atm2.yaml, name: atm2_300ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 300}}
  - {scenario: ../sim/atm2.yaml, name: atm2_1000ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 1000}}
  - ../sim/atm3.yaml
  - {scenario: ../sim/atm3.yaml, name: atm3_diffractive, set: {wfs.model: diffractive}}
  - {scenario: ../sim/atm3.yaml, name: atm3_10ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 10}}
  - {scenario: ../sim/atm3.yaml, name: atm3_100ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 100}}
  - {scenario: ../sim/atm3.yaml, name: atm3_1000ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 1000}}
  - ../sim/seven_layer.yaml
  - {scenario: ../sim/seven_layer.yaml, name: seven_layer_diffractive, set: {wfs.model: diffractive}}
  - {scenario: ../sim/seven_layer.yaml, name: seven_layer_10ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 10}}
  - {scenario: ../sim/seven_layer.yaml, name: seven_layer_100ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 100}}
  - {scenario: ../sim/seven_layer.yaml, name: seven_layer_1000ph,
     set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 1000}}
reconstructors:
  la: {learn_frames: 10000, regularisation: 1e-6}
paired_across:
  - {name: diffraction_atm1, a: [atm1_diffractive, la], b: [atm1, la]}
  - {name: noise_atm1_10ph, a: [atm1_10ph, la], b: [atm1_diffractive, la]}
  - {name: noise_atm1_100ph, a: [atm1_100ph, la], b: [atm1_diffractive, la]}
  - {name: noise_atm1_1000ph, a: [atm1_1000ph, la], b: [atm1_diffractive, la]}
  - {name: diffraction_atm2, a: [atm2_diffractive, la], b: [atm2, la]}
  - {name: noise_atm2_3ph, a: [atm2_3ph, la], b: [atm2_diffractive, la]}
  - {name: noise_atm2_10ph, a: [atm2_10ph, la], b: [atm2_diffractive, la]}
  - {name: noise_atm2_30ph, a: [atm2_30ph, la], b: [atm2_diffractive, la]}
  - {name: noise_atm2_100ph, a: [atm2_100ph, la], b: [atm2_diffractive, la]}
  - {name: noise_atm2_300ph, a: [atm2_300ph, la], b: [atm2_diffractive, la]}
  - {name: noise_atm2_1000ph, a: [atm2_1000ph, la], b: [atm2_diffractive, la]}
  - {name: diffraction_atm3, a: [atm3_diffractive, la], b: [atm3, la]}
  - {name: noise_atm3_10ph, a: [atm3_10ph, la], b: [atm3_diffractive, la]}
  - {name: noise_atm3_100ph, a: [atm3_100ph, la], b: [atm3_diffractive, la]}
  - {name: noise_atm3_1000ph, a: [atm3_1000ph, la], b: [atm3_diffractive, la]}
  - {name: diffraction_seven_layer, a: [seven_layer_diffractive, la], b: [seven_layer, la]}
  - {name: noise_seven_layer_10ph, a: [seven_layer_10ph, la], b: [seven_layer_diffractive, la]}
  - {name: noise_seven_layer_100ph, a: [seven_layer_100ph, la], b: [seven_layer_diffractive, la]}
  - {name: noise_seven_layer_1000ph, a: [seven_layer_1000ph, la], b: [seven_layer_diffractive, la]}
