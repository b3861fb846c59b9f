# The 4.2 m William Herschel Telescope as CANARY sees it.
diameter_m: 4.2
# Central obscuration / diameter. 0.25 (1.05 m) with the 0.5 illuminated-fraction rule gives
# CANARY's 36 valid subapertures (rows 3,5,7,6,7,5,3); any ratio in [0.15, 0.285] does.
obscuration: 0.25
nsub: 7                 # 7x7 Shack-Hartmann
pixels_per_subap: 8     # phase samples across a subaperture (7.5 cm)
valid_fraction: 0.5     # valid when >= 50% of the subaperture area is illuminated
