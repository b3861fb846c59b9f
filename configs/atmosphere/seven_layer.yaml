# Seven-layer profile (paper, fig. 8 and sec. 4: "arbitrary fictional", integrated r0 = 0.12 m).
# The paper gives the profile only as a figure, so this is our choice: a dominant ground layer
# and a spread of weaker layers up to 14 km, loosely shaped like a La Palma median profile.
r0_m: 0.12
L0_m: 30
layers:
  - {altitude_m: 0,     fraction: 0.40, wind_speed_mps: 7.5,  wind_direction_deg: 0}
  - {altitude_m: 1000,  fraction: 0.10, wind_speed_mps: 9,    wind_direction_deg: 30}
  - {altitude_m: 2500,  fraction: 0.10, wind_speed_mps: 12.5, wind_direction_deg: 330}
  - {altitude_m: 4000,  fraction: 0.15, wind_speed_mps: 15,   wind_direction_deg: 135}
  - {altitude_m: 7000,  fraction: 0.10, wind_speed_mps: 25,   wind_direction_deg: 270}
  - {altitude_m: 10000, fraction: 0.10, wind_speed_mps: 30,   wind_direction_deg: 250}
  - {altitude_m: 14000, fraction: 0.05, wind_speed_mps: 20,   wind_direction_deg: 240}
