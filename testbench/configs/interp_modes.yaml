# An RTL bench precision exercising what the default does not: the interpolated sigmoid, a
# narrowed layer-1 accumulator (products truncated before accumulation), and other narrowing
# modes (act_in AP_RND_INF / AP_SAT_SYM, output AP_TRN / AP_SAT_SYM). Not a hardware choice.
input:   ap_fixed<14,3,AP_RND_CONV,AP_SAT>
w1:      ap_fixed<14,auto,AP_RND_CONV,AP_SAT>
act_in:  ap_fixed<16,5,AP_RND_INF,AP_SAT_SYM>
act_out: ap_ufixed<16,0,AP_RND_CONV,AP_SAT>
w2:      ap_fixed<14,auto,AP_RND_CONV,AP_SAT>
output:  ap_fixed<14,13,AP_TRN,AP_SAT_SYM>
bias_width: acc
acc1: 30
acc2: exact
sigmoid: {method: interp, size: 64, range_log2: 3}
