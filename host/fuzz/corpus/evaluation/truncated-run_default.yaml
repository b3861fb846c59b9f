# The evaluation of `carmen run`'s embedded default (configs/run/default.yaml): atm2, the
# paper's median profile, noiseless, on 2,000 test frames. LS searched and L+A learned on
# calibration runs of atm2 (smaller searches than table2.yaml's: the run takes minutes);
# carmen_linear learned on the run's reduced training set. `carmen run` adds the CARMEN it
# trained (carmen) and its quantised network (carmen_fixed, carme