# Issue 15's stale L+A: L+A calibrated on one profile and applied unchanged after a layer
# moved. The ground plus a layer at 8 km (configs/sim/study_two_layer.yaml); the layer moves up
# by 250, 500, 1000 and 2000 m (there is no temporal evolution in the simulator: frames are
# independent draws, so "moves" means its altitude changed since calibration). Per
# displacement two cases share their test frames: moved_<d> with L+A learned on the moved
# profile (fresh) and moved_<d>_stale with L+A learned on the 8 km profile; paired_across gives
# stale - fresh. moved_0_stale against two_layer is the control: the two L+A differ only by
# their calibration draws. And the framing's corollary: r0 alone changed (atm2 at r0 0.08 m,
# L+A calibrated at 0.12 m) costs nothing without noise, since every covariance scales alike;
# L0 (atm2 at L0 10 m) changes the spectrum's shape and does cost. The linear MMSE of the
# ground-plus-one-layer and multi-layer priors never saw any of these profiles: paired: [la]
# sets them against fresh L+A, and the report against stale L+A.
name: study_stale
frames: 2000
seed: 2012
cases:
  - ../sim/study_two_layer.yaml
  - {scenario: ../sim/study_two_layer.yaml, name: moved_0_stale,
     calibrate_on: ../sim/study_two_layer.yaml}
  - {scenario: ../sim/study_two_layer.yaml, name: moved_250, set: {atmosphere.layers.1.altitude_m: 8250}}
  - {scenario: ../sim/study_two_layer.yaml, name: moved_250_stale,
     set: {atmosphere.layers.1.altitude_m: 8250}, calibrate_on: ../sim/study_two_layer.yaml}
  - {scenario: ../sim/study_two_layer.yaml, name: moved_500, set: {atmosphere.layers.1.altitude_m: 8500}}
  - {scenario: ../sim/study_two_layer.yaml, name: moved_500_stale,
     set: {atmosphere.layers.1.altitude_m: 8500}, calibrate_on: ../sim/study_two_layer.yaml}
  - {scenario: ../sim/study_two_layer.yaml, name: moved_1000, set: {atmosphere.layers.1.altitude_m: 9000}}
  - {scenario: ../sim/study_two_layer.yaml, name: moved_1000_stale,
     set: {atmosphere.layers.1.altitude_m: 9000}, calibrate_on: ../sim/study_two_layer.yaml}
  - {scenario: ../sim/study_two_layer.yaml, name: moved_2000, set: {atmosphere.layers.1.altitude_m: 10000}}
  - {scenario: ../sim/study_two_layer.yaml, name: moved_2000_stale,
     set: {atmosphere.layers.1.altitude_m: 10000}, calibrate_on: ../sim/study_two_layer.yaml}
  - {scenario: ../sim/atm2.yaml, name: atm2_r0_0.08, set: {atmosphere.r0_m: 0.08}}
  - {scenario: ../sim/atm2.yaml, name: atm2_r0_0.08_stale, set: {atmosphere.r0_m: 0.08},
     calibrate_on: ../sim/atm2.yaml}
  - {scenario: ../sim/atm2.yaml, name: atm2_L0_10, set: {atmosphere.L0_m: 10}}
  - {scenario: ../sim/atm2.yaml, name: atm2_L0_10_stale, set: {atmosphere.L0_m: 10},
     calibrate_on: ../sim/atm2.yaml}
reconstructors:
  la: {learn_frames: 10000, regularisation: 1e-6}
  linear_prior:
    - {name: ground_moving, training: ../training/prior_ground_moving.yaml}
    - {name: multi, training: ../training/prior_multi.yaml}
paired: [la]
paired_across:
  - {name: stale_0m, a: [moved_0_stale, la], b: [two_layer, la]}
  - {name: stale_250m, a: [moved_250_stale, la], b: [moved_250, la]}
  - {name: stale_500m, a: [moved_500_stale, la], b: [moved_500, la]}
  - {name: stale_1000m, a: [moved_1000_stale, la], b: [moved_1000, la]}
  - {name: stale_2000m, a: [moved_2000_stale, la], b: [moved_2000, la]}
  - {name: stale_r0, a: [atm2_r0_0.08_stale, la], b: [atm2_r0_0.08, la]}
  - {name: stale_L0, a: [atm2_L0_10_stale, la], b: [atm2_L0_10, la]}
