# L0 sweep on atm2 (paper, fig. 9b): 2 m (D/2) to 100 m; CARMEN trained at 30 m only.
name: L0_sweep
frames: 500
seed: 2018
cases:
  - {scenario: ../sim/atm2.yaml, name: atm2_L0_2, set: {atmosphere.L0_m: 2}}
  - {scenario: ../sim/atm2.yaml, name: atm2_L0_5, set: {atmosphere.L0_m: 5}}
  - {scenario: ../sim/atm2.yaml, name: atm2_L0_10, set: {atmosphere.L0_m: 10}}
  - {scenario: ../sim/atm2.yaml, name: atm2_L0_30, set: {atmosphere.L0_m: 30}}
  - {scenario: ../sim/atm2.yaml, name: atm2_L0_100, set: 