# Fixed-point formats of the CARMEN data path (docs/datapath.md), in the vendor spelling.
# "auto" integer bits: the fewest that hold the tensor's largest |value| after rounding.
# Provisional defaults: the quantisation study of issue 4 will choose them.
input:   ap_fixed<16,3,AP_RND_CONV,AP_SAT>     # slopes, arcsec (+-4)
w1:      ap_fixed<16,auto,AP_RND_CONV,AP_SAT>  # layer-1 weights (scaling folded in)
act_in:  ap_fixed<16,5,AP_RND_CONV,AP_SAT>     # sigmoid input (+-16)
act_out: ap_ufixed<16,0,AP_RND_CONV,AP_SAT>    # sigmoid output [0, 1)
w2:      ap_fixed<16,auto,AP_RND_CONV,AP_SAT>  # layer-2 weights (scaling folded in)
output:  ap_fixed<16,12,AP_RND_CONV,AP_SAT>    # Zernikes, nm (+-2048)
bias_width: 32                                 # biases at their accumulator's fraction
sigmoid: {size: 1024, range_log2: 3}           # 1024 entries over |u| in [0, 8)
