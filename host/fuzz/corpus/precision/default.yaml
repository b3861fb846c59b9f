# The default fixed-point formats of the CARMEN data path (docs/datapath.md), in the vendor
# spelling. Chosen by the quantisation study (scripts/quant_study.sh -> docs/results/
# quantisation.md): the smallest formats whose end-to-end WFE increase over the float CARMEN is
# at most 0.5 nm (+2 Monte-Carlo sigma) on each of atm1-3; the 1% set is
# docs/results/precision_relative.yaml. Weights' integer bits are 'auto' (from the stored
# weights); the data tensors' integer bits are those the study derived from calibration frames
# with 1 bit of headroom. iCE40 SB_MAC16 friendly: every multiplier operand <= 16 bits, and the
# accumulators (27 and 22 bits for the paper-trained CARMEN) fit its 32-bit accumulator.
input:   ap_fixed<10,3,AP_RND_CONV,AP_SAT>
w1:      ap_fixed<12,auto,AP_RND_CONV,AP_SAT>
act_in:  ap_fixed<11,4,AP_RND_CONV,AP_SAT>
act_out: ap_ufixed<7,0,AP_RND_CONV,AP_SAT>
w2:      ap_fixed<12,auto,AP_RND_CONV,AP_SAT>
output:  ap_fixed<12,14,AP_RND_CONV,AP_SAT>
bias_width: acc
acc1: exact
acc2: 22
sigmoid: {method: table, size: 256, range_log2: 3}
