# The wide reference of the quantisation study (configs/qstudy/default.yaml): every tensor 20
# bits with 'auto' integer bits (data tensors from calibration frames, 1 bit of headroom), exact
# accumulators and an interpolated sigmoid (max error ~1e-6). Each curve of the study narrows
# one tensor from here. Not a hardware configuration: see default.yaml.
i