# The default fixed-point formats of the CARMEN data path (docs/datapath.md), in the vendor
# spelling. Chosen by the quantisation study (scripts/quant_study.sh -> docs/results/
# quantisation.md): the smallest formats whose end-to-end WFE increase over the float CARMEN is
# at most 0.5 nm (+2 Monte-Carlo sigma) on each of atm1-3; the 1% set is
# docs/results/precision_relative.yaml. Weights' integer bits are 'auto' (from the stored
# weights); the data tensors' integer bits are those the study derived from calibration frames
# w