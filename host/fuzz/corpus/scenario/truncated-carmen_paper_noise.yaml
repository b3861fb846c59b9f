# CARMEN's noise-trained set (paper, sec. 4.2): the training scenario of carmen_paper.yaml
# seen through the diffractive Shack-Hartmann WFS with photon and read noise (100 photons per
# subaperture, 0.2 e-), as the paper trains its network for the noise study.
name: carmen_paper_noise
seed: 13
fra