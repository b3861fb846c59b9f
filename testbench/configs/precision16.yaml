# The 16-bit reference precision of the RTL benches: quant::Precision's built-in defaults
# (golden_model/quant/include/carmen/quant/network.h) spelled out, with exact accumulators.
input:   ap_fixed<16,3,AP_RND_CONV,AP_SAT>
w1:      ap_fixed<16,auto,AP_RND_CONV,AP_SAT>
act_in:  ap_fixed<16,5,AP_RND_CONV,AP_SAT>
act_out: ap_ufixed<16,0,AP_RND_CONV,AP_SAT>
w2:      ap_fixed<16,auto,AP_RND_CONV,AP_SAT>
output:  ap_fixed<16,12,AP_RND_CONV,AP_SAT>
bias_width: acc
acc1: exact
acc2: exact
sigmoid: {method: table, size: 1024, range_log2: 3}
