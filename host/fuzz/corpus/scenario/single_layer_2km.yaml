# One layer at 2 km, r0 = 0.12 m, L0 = 30 m: a profile like CARMEN's training frames, to see
# the network on its own training distribution (the training altitudes are 100.6 m apart).
name: single_layer_2km
seed: 1
frames: 1000
telescope: ../telescope/wht.yaml
asterism: ../asterism/canary_ring30.yaml
wfs: ../wfs/shwfs_7x7.yaml
atmosphere:
  r0_m: 0.12
  L0_m: 30
  layers:
    - {altitude_m: 2000, fraction: 1.0}
