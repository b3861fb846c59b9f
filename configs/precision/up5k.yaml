# The formats of the 8-lane iCE40 UP5K build (carmen_core WeightRam = spram_pairs: two lanes'
# W1 words share each 16-bit SPRAM word, docs/results/hardware.md): the default formats
# (default.yaml, the quantisation study's 0.5 nm set) with w1 narrowed to 8 bits, the width the
# study's 1% set (docs/results/precision_relative.yaml) also takes. What it costs in WFE against
# the float network is measured by the study (configs/qstudy/default.yaml, `candidates`) and
# quoted in docs/results/quantisation.md and hardware.md.
input:   ap_fixed<10,3,AP_RND_CONV,AP_SAT>
w1:      ap_fixed<8,auto,AP_RND_CONV,AP_SAT>
act_in:  ap_fixed<11,4,AP_RND_CONV,AP_SAT>
act_out: ap_ufixed<7,0,AP_RND_CONV,AP_SAT>
w2:      ap_fixed<12,auto,AP_RND_CONV,AP_SAT>
output:  ap_fixed<12,14,AP_RND_CONV,AP_SAT>
bias_width: acc
acc1: exact
acc2: 22
sigmoid: {method: table, size: 256, range_log2: 3}
