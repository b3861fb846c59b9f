# The wide reference of the quantisation study (configs/qstudy/default.yaml): every tensor 20
# bits with 'auto' integer bits (data tensors from calibration frames, 1 bit of headroom), exact
# accumulators and an interpolated sigmoid (max error ~1e-6). Each curve of the study narrows
# one tensor from here. Not a hardware configuration: see default.yaml.
input:   ap_fixed<20,auto,AP_RND_CONV,AP_SAT>
w1:      ap_fixed<20,auto,AP_RND_CONV,AP_SAT>
act_in:  ap_fixed<20,auto,AP_RND_CONV,AP_SAT>
act_out: ap_ufixed<20,0,AP_RND_CONV,AP_SAT>
w2:      ap_fixed<20,auto,AP_RND_CONV,AP_SAT>
output:  ap_fixed<20,auto,AP_RND_CONV,AP_SAT>
headroom_bits: 1
bias_width: acc
sigmoid: {method: interp, size: 1024, range_log2: 3}
