# The hardware in the loop (scripts/hardware_in_the_loop.sh -> docs/results/
# hardware_in_the_loop.md): the paper-trained CARMEN in float and through the fixed-point data
# path, the integer reference (carmen_fixed) and the Verilated RTL (carmen_rtl), on the same
# test frames of the paper's atm1-3. The quantised network (`carmen quantize` at the default
# precision, 4 l