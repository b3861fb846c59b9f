# The multi-layer prior (configs/atmosphere/prior_multi.yaml, the profiles of prior_multi.yaml)
# seen through the diffractive Shack-Hartmann WFS at 10 photons per subaperture and 0.2 e- read
# noise: issue 15's low-light regime, where the thresholded centre of gravity is far from
# linear (docs/results/carmen_study.md, gap 2). 300 profiles of 200 frames, 60,000 frames; the
# seed differs from the noiseless set's, so the frames are not the same draws.
name: prior_multi_10ph
seed: 31
frames: 200             # frames per profile
telescope: ../telescope/wht.yaml
asterism: ../asterism/canary_ring30.yaml
wfs:
  model: diffractive
  noise: true
  diffractive: {photons_per_subap: 10, read_noise_e: 0.2}
atmosphere: ../atmosphere/prior_multi.yaml
