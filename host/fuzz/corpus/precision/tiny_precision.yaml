# The fuzz fixtures' precision (scripts/fuzz_seeds.sh): the default formats with a 32-entry
# sigmoid table and a narrowed second accumulator, so that the network's images stay small.
input:   ap_fixed<10,3,AP_RND_CONV,AP_SAT>
w1:      ap_fixed<12,auto,AP_RND_CONV,AP_SAT>
act_in:  ap_fixed<11,4,AP_RND_CONV,AP_SAT>
act_out: ap_ufixed<7,0,AP_RND_CONV,AP_SAT>
w2:      ap_fixed<12,auto,AP_RND_CONV,AP_SAT>
output:  ap_fixed<12,14,AP_RND_CONV,AP_SAT>
bias_width: acc
acc1: exact
acc2: 22
sigmoid: {method: table, size: 32, range_log2: 3}
