# Chosen by the quantisation study: smallest formats with at most 0.50 nm WFE increase on every case (+2 sigma),
# measured by: build/host/carmen qstudy --config configs/qstudy/default.yaml --weights build/carmen/carmen_paper.json --out build/qstudy
# source revision f0bf55292e41 (docs/results/quantisation.md)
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
