# The formal proof's formats (scripts/formal.py): the narrowest that keep the data path's every
# stage (a real multiply, both narrowings, a 4-entry sigmoid table, b1 and b2), so that the
# solver's arithmetic stays small. No control signal of carmen_core depends on a format; the
# shipped formats are configs/precision/default.yaml. Not a hardware choice.
input:   ap_fixed<4,2,AP_RND_CONV,AP_SAT>
w1:      ap_fixed<4,auto,AP_RND_CONV,AP_SAT>
act_in:  ap_fixed<4,2,AP_RND_CONV,AP_SAT>
act_out: ap_ufixed<3,0,AP_RND_CONV,AP_SAT>
w2:      ap_fixed<4,auto,AP_RND_CONV,AP_SAT>
output:  ap_fixed<5,10,AP_RND_CONV,AP_SAT>
bias_width: acc
acc1: exact
acc2: exact
sigmoid: {method: table, size: 4, range_log2: 1}
