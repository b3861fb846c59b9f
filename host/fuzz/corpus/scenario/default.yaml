# The embedded default scenario (compiled into carmen): atm2, the paper's median La Palma
# profile, on the CANARY-like system with the built-in defaults (4.2 m, 7x7 SH, three NGS on a
# 30 arcsec ring, geometric slopes). Used when `carmen simulate` gets no --config.
name: default_atm2
seed: 1
frames: 2000
atmosphere:
  r0_m: 0.12
  L0_m: 30
  layers:
    - {altitude_m: 0,     fraction: 0.45, wind_speed_mps: 7.5,  wind_direction_deg: 0}
    - {altitude_m: 2500,  fraction: 0.15, wind_speed_mps: 12.5, wind_direction_deg: 330}
    - {altitude_m: 4000,  fraction: 0.30, wind_speed_mps: 15,   wind_direction_deg: 135}
    - {altitude_m: 13500, fraction: 0.10, wind_speed_mps: 20,   wind_direction_deg: 240}
