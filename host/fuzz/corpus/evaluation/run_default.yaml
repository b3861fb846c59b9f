# The evaluation of `carmen run`'s embedded default (configs/run/default.yaml): atm2, the
# paper's median profile, noiseless, on 2,000 test frames. LS searched and L+A learned on
# calibration runs of atm2 (smaller searches than table2.yaml's: the run takes minutes);
# carmen_linear learned on the run's reduced training set. `carmen run` adds the CARMEN it
# trained (carmen) and its quantised network (carmen_fixed, carmen_rtl) on the same frames.
name: run_default
frames: 2000
seed: 2012
cases:
  - ../sim/atm2.yaml
reconstructors:
  ls: {calibration_frames: 1000, altitude_sets: [[0], [0, 4000], [0, 4000, 12000]],
       pitches_m: [0.6], conditionings: [1e-3, 1e-2, 1e-1]}
  la: {learn_frames: 5000, regularisation: 1e-6}
  carmen_linear: {training: ../training/reduced.yaml, frames_per_altitude: 150,
                  regularisation: 1e-6}
