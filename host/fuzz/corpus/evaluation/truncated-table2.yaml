# The paper's table 2: atm1-3, noiseless (geometric slopes), CARMEN unchanged between cases,
# LS optimised and L+A learned per case on calibration runs of the same atmosphere with
# different phase maps; and the three run in sequence (fig. 4: frames pooled).
name: table2
frames: 1000
seed: 2012
cases:
  - ../sim/atm1.yaml
  - ../sim/atm2.yaml
  - ../sim/atm3.yaml
combined:
  - {name: sequence, cases: [atm1, atm2, atm3]}
reconstructors:
  ls: {calibration_frames: 3000, altitud