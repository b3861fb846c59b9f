# `carmen run`'s embedded default (compiled into carmen): the whole flow in a few minutes.
#   training   CARMEN trained on the reduced single-layer set (32 altitudes x 150 screens);
#   quantize   its weights at the default precision on 4 lanes (the UP5K build): ROM images;
#   evaluation atm2: uncorrected, ideal, LS, L+A, carmen_linear, CARMEN in float, and its
#              quantised network through the integer reference and the Verilated RTL (the
#              hardware's P