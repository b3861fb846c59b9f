# Test scenario extreme_10km on the CANARY-like system (paper, sec. 4).
name: extreme_10km
seed: 1
frames: 1000
telescope: ../telescope/wht.yaml
asterism: ../asterism/canary_ring30.yaml
wfs: ../wfs/shwfs_7x7.yaml
atmosphere: ../atmosphere/extreme_10km.yaml
