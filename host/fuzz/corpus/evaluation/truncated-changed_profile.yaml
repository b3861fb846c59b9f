# The case the paper argues from but does not tabulate: LS and L+A calibrated on atm1 and
# applied unchanged to atm2 and atm3 (the profile changed since calibration), beside the same
# unchanged CARMEN.
name: changed_profile
frames: 1000
seed: 2013
cases:
  - ../sim/atm1.yaml
  - {scenario: ../sim/atm2.yaml, calibrate_on: ../sim/atm1.yaml}
  - {scenario: ../sim/atm3.yaml, calibrate_on: ../sim/atm1.yaml}
reconstructors:
  ls: {calibration