# A prior of random multi-layer profiles (issue 15's design study), shared by the noiseless
# training set (configs/training/prior_multi.yaml) and its noisy versions (prior_multi_*ph.yaml).
# Each profile (host/include/carmen/host/profile_prior.h):
#   layers: 2 to 7, uniform;
#   a ground layer (0 m) holding 35-85% of the Cn2, uniform (atm1-3 and the seven-layer
#   profile hold 40-80%);
#   the other layers at altitudes uniform in 500-15500 m, sharing the rest of the Cn2 in
#   fractions uniform on the simplex;
#   r0 at 500 nm log-uniform in 0.08-0.17 m (atm3 0.085, atm1 0.16);
#   L0 20, 30 or 50 m, equally likely.
# atm1-3 and seven_layer lie inside its support but are none of its draws.
profile_prior:
  profiles: 300
  seed: 15
  layers: {min: 2, max: 7}
  ground_fraction: {min: 0.35, max: 0.85}
  altitude_m: {min: 500, max: 15500}
  r0_m: {min: 0.08, max: 0.17}
  L0_m: [20, 30, 50]
