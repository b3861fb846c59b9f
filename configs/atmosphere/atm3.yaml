# La Palma bad seeing (paper, table 1: atm3). r0 at 500 nm, L0 = 30 m.
r0_m: 0.085
L0_m: 30
layers:
  - {altitude_m: 0,     fraction: 0.80, wind_speed_mps: 10,   wind_direction_deg: 0}
  - {altitude_m: 6500,  fraction: 0.05, wind_speed_mps: 15,   wind_direction_deg: 330}
  - {altitude_m: 10000, fraction: 0.10, wind_speed_mps: 17.5, wind_direction_deg: 135}
  - {altitude_m: 15500, fraction: 0.05, wind_speed_mps: 25,   wind_direction_deg: 240}
