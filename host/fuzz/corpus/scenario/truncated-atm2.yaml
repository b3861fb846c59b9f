# Test scenario atm2 on the CANARY-like system (paper, sec. 4).
name: atm2
seed: 1
frames: 1000
telescope: ../telesc