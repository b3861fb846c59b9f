# Test scenario extreme_10km on the CANARY-like system (paper, sec. 4).
name: extreme_10km
seed: 1
frames: 1000
telescope: ../te