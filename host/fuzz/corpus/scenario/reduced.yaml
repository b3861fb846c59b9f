# A reduced CARMEN training set: the paper's single layer (configs/training/carmen_paper.yaml)
# at 32 altitudes instead of 155, 150 screens each instead of 1000 (4,800 frames: seconds to
# simulate and to train). What the test suite's trained network and the main job's quick run
# learn on; the paper's set is for the paper's numbers.
name: carmen_reduced
seed: 5
frames: 150
telescope: ../telescope/wht.yaml
asterism: ../asterism/canary_ring30.yaml
wfs: ../wfs/shwfs_7x7.yaml
atmosphere:
  r0_m: 0.12
  L0_m: 30
  single_layer_sweep:
    altitude_start_m: 0
    altitude_stop_m: 15500
    count: 32
