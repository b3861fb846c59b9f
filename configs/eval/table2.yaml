# The paper's table 2: atm1-3, noiseless (geometric slopes), CARMEN unchanged between cases,
# L+A learned per case on a calibration run of the same atmosphere with different phase maps.
name: table2
frames: 1000
seed: 2012
cases:
  - ../sim/atm1.yaml
  - ../sim/atm2.yaml
  - ../sim/atm3.yaml
reconstructors:
  la: {learn_frames: 10000, regularisation: 1e-6}
  carmen_linear: {training: ../training/carmen_paper.yaml, frames_per_altitude: 300,
                  regularisation: 1e-6}
