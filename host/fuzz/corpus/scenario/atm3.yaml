# Test scenario atm3 on the CANARY-like system (paper, sec. 4).
name: atm3
seed: 1
frames: 1000
telescope: ../telescope/wht.yaml
asterism: ../asterism/canary_ring30.yaml
wfs: ../wfs/shwfs_7x7.yaml
atmosphere: ../atmosphere/atm3.yaml
