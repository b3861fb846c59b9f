# The hardware in the loop (scripts/hardware_in_the_loop.sh -> docs/results/
# hardware_in_the_loop.md): the paper-trained CARMEN in float and through the fixed-point data
# path, the integer reference (carmen_fixed) and the Verilated RTL (carmen_rtl), on the same
# test frames of the paper's atm1-3. The quantised network (`carmen quantize` at the default
# precision, 4 lanes: the UP5K build) is given with --net; the float weights with --weights.
name: hardware_in_the_loop
frames: 1000
seed: 2012
cases:
  - ../sim/atm1.yaml
  - ../sim/atm2.yaml
  - ../sim/atm3.yaml
reconstructors:
  carmen: {weights: ../../build/carmen/carmen_paper.json}
  carmen_fixed: {net: ../../build/hil/net_l4}
  carmen_rtl: {net: ../../build/hil/net_l4, threads: 2}
