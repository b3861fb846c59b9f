# `carmen run --config configs/run/paper.yaml`: the flow at the paper's size. CARMEN trained on
# the paper's training set (configs/training/carmen_paper.yaml: 155 altitudes x 1000 screens,
# about 5 minutes to simulate and train on 2 cores), table 2's evaluation (atm1-3 and the
# sequence, 1,000 frames each, LS and L+A searched as in the paper) with carmen_fixed and
# carmen_rtl beside the float network, 2,000 frames of co-simulation. About 10 minutes on 2
# cores once built.
name: paper
training:
  scenario: ../training/carmen_paper.yaml
quantize:
  precision: ../precision/default.yaml
  lanes: 4
evaluation:
  config: ../eval/table2.yaml
  hardware: [fixed, rtl]
cosim:
  frames: 2000
  backends: [fixed, hls, rtl]
