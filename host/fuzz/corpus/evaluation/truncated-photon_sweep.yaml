# Photon sweep of the noise comparison on atm2 (3 to 1000 photons per subaperture, 0.2 e-).
name: photon_sweep
frames: 500
seed: 2016
cases:
  - {scenario: ../sim/atm2.yaml, name: atm2_3ph, set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 3}}
  - {scenario: ../sim/atm2.yaml, name: atm2_10ph, set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 10}}
  - {scenario: ../sim/atm2.yaml, name: atm2_30ph, set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 30}}
  - {scenario: ../sim/atm2.yaml, name: atm2_100ph, set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 100}}
  - {scenario: ../si