# A prior of two-layer profiles (issue 15's design study): the ground layer plus one layer
# anywhere in 500-15500 m, 300 profiles of 200 frames each, 60,000 frames in all. Each profile
# (host/include/carmen/host/profile_prior.h):
#   a ground layer (0 m) holding 35-85% of the Cn2, uniform; the other layer the rest, at an
#   altitude uniform in 500-15500 m;
#   r0 = 0.12 m and L0 = 30 m, as in the paper's single-layer training set.
name: prior_ground_moving
seed: 22
frames: 200             # frames per profile
telescope: ../telescope/wht.yaml
asterism: ../asterism/canary_ring30.yaml
wfs: ../wfs/shwfs_7x7.yaml
atmosphere:
  r0_m: 0.12
  L0_m: 30
  profile_prior:
    profiles: 300
    seed: 16
    layers: {min: 2, max: 2}
    ground_fraction: {min: 0.35, max: 0.85}
    altitude_m: {min: 500, max: 15500}
