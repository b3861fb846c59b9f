# An RTL bench precision exercising the PLAN sigmoid (its narrowing to act_out by act_out's own
# modes, an act_out with one integer bit), wrapping act_in and output (AP_WRAP), AP_RND_ZERO,
# AP_RND and AP_RND_MIN_INF, and biases narrower than their accumulators. Not a hardware choice.
input:   ap_fixed<12,3,AP_RND_CONV,AP_SAT>
w1:      ap_fixed<10,auto,AP_RND_CONV,AP_SAT>
act_in:  ap_fixed<12,4,AP_RND_ZERO,AP_WRAP>
act_out: ap_ufixed<9,1,AP_RND_MIN_INF,AP_SAT_ZERO>
w2:      ap_fixed<10,auto,AP_RND_CONV,AP_SAT>
output:  ap_fixed<12,14,AP_RND,AP_WRAP>
bias_width: 24
acc1: exact
acc2: 20
sigmoid: {method: plan}
