# A reduced CARMEN training set: the paper's single layer (configs/training/carmen_paper.yaml)
# at 32 altitudes instead of 155, 150 screens each instead of 1000 (4,800 frames: seconds to
# simulate and to train). What the test suite's trained network and the main job's quick run
# learn on; the pape