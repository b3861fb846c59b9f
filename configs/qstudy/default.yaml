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
  input:   [6, 7, 8, 9, 10, 11, 12, 13, 14, 16]
  w1:      [4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 16]
  act_in:  [6, 7, 8, 9, 10, 11, 12, 13, 14, 16]
  act_out: [4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 16]
  w2:      [4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 16]
  output:  [6, 7, 8, 9, 10, 11, 12, 13, 14, 16]
sigmoid:
  table: [16, 32, 64, 128, 256, 512, 1024, 2048, 4096]
  interp: [4, 8, 16, 32, 64, 128]
  plan: true
accumulators: [12, 14, 16, 18, 20, 22, 24, 26, 28, 30, 32, 34, 36]
thresholds: {relative: 0.01, absolute_nm: 0.5}
# Precision files measured as they are, on the same frames: the shipped default and the 8-lane
# UP5K build's formats (8-bit w1), whose cost docs/results/hardware.md quotes.
candidates: [../precision/default.yaml, ../precision/up5k.yaml]
