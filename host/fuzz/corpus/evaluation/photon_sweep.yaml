# Photon sweep of the noise comparison on atm2 (3 to 1000 photons per subaperture, 0.2 e-).
name: photon_sweep
frames: 500
seed: 2016
cases:
  - {scenario: ../sim/atm2.yaml, name: atm2_3ph, set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 3}}
  - {scenario: ../sim/atm2.yaml, name: atm2_10ph, set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 10}}
  - {scenario: ../sim/atm2.yaml, name: atm2_30ph, set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 30}}
  - {scenario: ../sim/atm2.yaml, name: atm2_100ph, set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 100}}
  - {scenario: ../sim/atm2.yaml, name: atm2_300ph, set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 300}}
  - {scenario: ../sim/atm2.yaml, name: atm2_1000ph, set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 1000}}
reconstructors:
  ls: {calibration_frames: 2000, altitude_sets: [[0], [0, 4000]], pitches_m: [0.6],
       conditionings: [1e-3, 1e-2, 1e-1, 1]}
  la: {learn_frames: 5000, regularisation: 1e-6, learn: both}
  carmen_linear: {training: ../training/carmen_paper_noise.yaml, frames_per_altitude: 100,
                  regularisation: 1e-6}
  carmen: {weights: ../../build/carmen/carmen_paper_noise.json}
