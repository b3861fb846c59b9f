# The fuzz fixtures' precision (scripts/fuzz_seeds.sh): the default formats with a 32-entry
# sigmoid table and a narrowed second accumulator, so that the network's images stay small.
input:   ap_fixed<10,3,AP_RND_CONV,AP_SAT>
w1:      ap_fixed<12,auto,AP_RND_CONV,AP_