# Issue 15's out-of-prior family: six profiles drawn from outside every training prior
# (configs/training/prior_*.yaml, carmen_paper.yaml). Each (host/include/carmen/host/profile_prior.h):
#   layers: 2 to 4, uniform;
#   a weak ground layer (0 m) holding 15-30% of the Cn2 (the priors: 35-85%, or all of a
#   single layer);
#   every other layer at 16-18 km (the priors: up to 15.5 km), sharing the rest of the Cn2 in
#   fractions uniform on the simplex;
#   r0 at 500 nm log-uniform in 0.07-0.078 m (the priors: 0.08-0.17 m);
#   L0 10 or 15 m (the priors: 20-50 m).
name: outside
seed: 23
frames: 1000
telescope: ../telescope/wht.yaml
asterism: ../asterism/canary_ring30.yaml
wfs: ../wfs/shwfs_7x7.yaml
atmosphere:
  profile_prior:
    profiles: 6
    seed: 17
    layers: {min: 2, max: 4}
    ground_fraction: {min: 0.15, max: 0.3}
    altitude_m: {min: 16000, max: 18000}
    r0_m: {min: 0.07, max: 0.078}
    L0_m: [10, 15]
