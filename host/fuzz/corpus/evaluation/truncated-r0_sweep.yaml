# r0 sweep on atm2 (paper, fig. 9a): 0.05 to 0.25 m at 500 nm; CARMEN trained at 0.12 m only.
name: r0_sweep
frames: 500
seed: 2017
cases:
  - {scenario: ../sim/atm2.yaml, name: atm2_r0_0.05, set: {atmosphere.r0_m: 0.05}}
  - {scenario: ../sim/atm2.yaml, name: atm2_r0_0.08, set: {atmosphere.r0_m: 0.08}}
  - {scenario: ../sim/atm2.yaml, name: atm2_r0_0.12, set: {atmosphere.r0_m: 0.12}}
  - {scenario: ../sim/atm2.yaml, name: atm2_r0_0.18, set: {atmosphere.r0_m: 0.18}}
  - {scenario: ../sim/atm2.yaml, name: atm2_