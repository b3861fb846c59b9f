# CARMEN's noise-trained set (paper, sec. 4.2): the training scenario of carmen_paper.yaml
# seen through the diffractive Shack-Hartmann WFS with photon and read noise (100 photons per
# subaperture, 0.2 e-), as the paper trains its network for the noise study.
name: carmen_paper_noise
seed: 13
frames: 1000
telescope: ../telescope/wht.yaml
asterism: ../asterism/canary_ring30.yaml
wfs:
  model: diffractive
  noise: true
  diffractive: {photons_per_subap: 100, read_noise_e: 0.2}
atmosphere:
  r0_m: 0.12
  L0_m: 30
  single_layer_sweep: {altitude_start_m: 0, altitude_stop_m: 15500, count: 155}
