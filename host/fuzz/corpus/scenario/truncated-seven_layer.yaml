# Test scenario seven_layer on the CANARY-like system (paper, sec. 4).
name: seven_layer
seed: 1
frames: 1000
telescope: ../tel