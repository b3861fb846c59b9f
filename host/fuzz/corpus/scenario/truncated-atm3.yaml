# Test scenario atm3 on the CANARY-like system (paper, sec. 4).
name: atm3
seed: 1
frames: 1000
telescope: ../telesc