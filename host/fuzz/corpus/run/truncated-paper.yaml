# `carmen run --config configs/run/paper.yaml`: the flow at the paper's size. CARMEN trained on
# the paper's training set (configs/training/carmen_paper.yaml: 155 altitudes x 1000 screens,
# about 5 minutes to simulate and train on 2 cores), table 2's evaluation (atm1-3 and the
# sequence, 1,000 frames each, LS and L+A searched as in the paper) with carmen_fi