# Bench precision: PLAN sigmoid, both accumulators narrowed (products truncated), modes other
# than the defaults at every narrowing step.
input:   ap_fixed<12,3,AP_RND,AP_SAT>
w1:      ap_fixed<14,auto,AP_RND_INF,AP_SAT>
act_in:  ap_fixed<12,4,AP_TRN,AP_SAT_SYM>
act_out: ap_ufixed<10,0,AP_RND_ZERO,AP_SAT>
w2:      ap_fixed<13,auto,AP_RND_CONV,AP_SAT>
output:  ap_fixed<14,13,AP_RND_MIN_INF,AP_SAT>
acc1: 26
acc2: 20
sigmoid: {method: plan}
