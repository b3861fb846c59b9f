# La Palma median seeing (paper, table 1: atm2). r0 at 500 nm, L0 = 30 m.
r0_m: 0.12
L0_m: 30
layers:
  - {altitude_m: 0,     fraction: 0.45, wind_speed_mps: 7.5,  wind_direction_deg: 0}
  - {altitude_m: 2500,  fraction: 0.15, wind_speed_mps: 12.5, wind_direction_deg: 330}
  - {altitude_m: 4000,  fraction: 0.30, wind_speed_mps: 15,   wind_direction_deg: 135}
  - {altitude_m: 13500, fraction: 0.10, wind_speed_mps: 20,   wind_direction_deg: 240}
