# Test scenario atm1 on the CANARY-like system (paper, sec. 4).
name: atm1
seed: 1
frames: 1000
telescope: ../telesc