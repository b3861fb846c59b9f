# Test scenario extreme_5km on the CANARY-like system (paper, sec. 4).
name: extreme_5km
seed: 1
frames: 1000
telescope: ../tel