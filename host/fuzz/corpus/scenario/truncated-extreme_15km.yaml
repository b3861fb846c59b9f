# Test scenario extreme_15km on the CANARY-like system (paper, sec. 4).
name: extreme_15km
seed: 1
frames: 1000
telescope: ../te