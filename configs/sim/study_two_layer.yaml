# Issue 15's stale-L+A profile: the ground layer and one layer at 8 km, which the study moves by
# 250-2000 m (configs/eval/study_stale.yaml: atmosphere.layers.1.altitude_m) to see what L+A
# calibrated here loses when the layer moves. r0 = 0.12 m and L0 = 30 m, as atm2.
name: two_layer
seed: 1
frames: 1000
telescope: ../telescope/wht.yaml
asterism: ../asterism/canary_ring30.yaml
wfs: ../wfs/shwfs_7x7.yaml
atmosphere:
  r0_m: 0.12
  L0_m: 30
  layers:
    - {altitude_m: 0, fraction: 0.65}
    - {altitude_m: 8000, fraction: 0.35}
