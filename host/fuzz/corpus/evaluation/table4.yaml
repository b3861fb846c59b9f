# The paper's table 4: photon and read noise (100 photons per subaperture, 0.2 e-, diffractive
# 20x20-pixel WFS, thresholded CoG). CARMEN trained on noisy slopes (as the paper does), LS
# conditioning re-tuned on noisy calibration frames, L+A learned noiseless as in the paper
# (`la`) and on noisy slopes too (`la_noisy`): CARMEN is trained on noise, so the fair
# comparison gives L+A the same chance.
name: table4
frames: 1000
seed: 2015
cases:
  - {scenario: ../sim/atm1.yaml, set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 100, wfs.diffractive.read_noise_e: 0.2}}
  - {scenario: ../sim/atm2.yaml, set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 100, wfs.diffractive.read_noise_e: 0.2}}
  - {scenario: ../sim/atm3.yaml, set: {wfs.noise: true, wfs.diffractive.photons_per_subap: 100, wfs.diffractive.read_noise_e: 0.2}}
reconstructors:
  ls: {calibration_frames: 3000, altitude_sets: [[0], [0, 4000], [0, 8000], [0, 12000],
                                                 [0, 4000, 12000]],
       pitches_m: [0.6, 0.42], conditionings: [1e-4, 1e-3, 1e-2, 1e-1]}
  la: {learn_frames: 10000, regularisation: 1e-6, learn: both}
  carmen_linear: {training: ../training/carmen_paper_noise.yaml, frames_per_altitude: 100,
                  regularisation: 1e-6}
  carmen: {weights: ../../build/carmen/carmen_paper_noise.json}
