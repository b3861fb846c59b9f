# `carmen run`'s embedded default (compiled into carmen): the whole flow in a few minutes.
#   training   CARMEN trained on the reduced single-layer set (32 altitudes x 150 screens);
#   quantize   its weights at the default precision on 4 lanes (the UP5K build): ROM images;
#   evaluation atm2: uncorrected, ideal, LS, L+A, carmen_linear, CARMEN in float, and its
#              quantised network through the integer reference and the Verilated RTL (the
#              hardware's PSF), all on the same test frames;
#   cosim      500 frames through the integer reference, hls/ and rtl/, bit for bit and cycles.
# Paths are relative to this file. configs/run/paper.yaml is the same flow at the paper's size.
name: default
training:
  scenario: ../training/reduced.yaml
  epochs: 40
quantize:
  precision: ../precision/default.yaml
  lanes: 4
evaluation:
  config: ../eval/run_default.yaml
  hardware: [fixed, rtl]
cosim:
  frames: 500
  backends: [fixed, hls, rtl]
