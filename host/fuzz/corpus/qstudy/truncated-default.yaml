# The quantisation study of docs/results/quantisation.md (`carmen qstudy`, see
# carmen/host/qstudy.h): the paper's three test atmospheres, paired frames, one tensor narrowed
# at a time from the wide base, then the smallest passing formats combined.
name: quantisation
cases: [../sim/atm1.yaml, ../sim/atm2.yaml, ../sim/atm3.yaml]
frames: 4000
calibration_frames: 2000
psf_frames: 400
seed: 3000
base: ../precision/study_base.yaml
widths:
  input:   [6, 7, 8, 9, 10, 11, 12, 13, 14, 1