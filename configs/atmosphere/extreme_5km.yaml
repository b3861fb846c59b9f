# Extreme two-layer case (paper, table 3): 50% at the ground, 50% at 5 km.
# The paper gives no r0 for these cases. Its uncorrected WFE for them (767-818 nm) is close to
# atm2's 817 nm, so we take atm2's r0 = 0.12 m. Winds are not given; they are for the record.
r0_m: 0.12
L0_m: 30
layers:
  - {altitude_m: 0,     fraction: 0.5, wind_speed_mps: 7.5, wind_direction_deg: 0}
  - {altitude_m: 5000, fraction: 0.5, wind_speed_mps: 20,  wind_direction_deg: 240}
