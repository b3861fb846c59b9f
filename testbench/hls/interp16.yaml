# Bench precision: 16-bit formats, exact accumulators, interpolated sigmoid (65 entries).
input:   ap_fixed<16,3,AP_RND_CONV,AP_SAT>
w1:      ap_fixed<16,auto,AP_RND_CONV,AP_SAT>
act_in:  ap_fixed<16,5,AP_RND_CONV,AP_SAT>
act_out: ap_ufixed<16,0,AP_RND_CONV,AP_SAT>
w2:      ap_fixed<16,auto,AP_RND_CONV,AP_SAT>
output:  ap_fixed<16,12,AP_RND_CONV,AP_SAT>
sigmoid: {method: interp, size: 64, range_log2: 3}
