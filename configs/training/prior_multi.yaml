# A prior of random multi-layer profiles (issue 15's design study): 300 profiles of 200 frames
# each, 60,000 frames in all. Each profile (host/include/carmen/host/profile_prior.h):
#   layers: 2 to 7, uniform;
#   a ground layer (0 m) holding 35-85% of the Cn2, uniform (atm1-3 and the seven-layer
#   profile hold 40-80%);
#   the other layers at altitudes uniform in 500-15500 m, sharing the rest of the Cn2 in
#   fractions uniform on the simplex;
#   r0 at 500 nm log-uniform in 0.08-0.17 m (atm3 0.085, atm1 0.16);
#   L0 20, 30 or 50 m, equally likely.
# atm1-3 and seven_layer lie inside its support but are none of its draws.
name: prior_multi
seed: 21
frames: 200             # frames per profile
telescope: ../telescope/wht.yaml
asterism: ../asterism/canary_ring30.yaml
wfs: ../wfs/shwfs_7x7.yaml
atmosphere:
  profile_prior:
    profiles: 300
    seed: 15
    layers: {min: 2, max: 7}
    ground_fraction: {min: 0.35, max: 0.85}
    altitude_m: {min: 500, max: 15500}
    r0_m: {min: 0.08, max: 0.17}
    L0_m: [20, 30, 50]
