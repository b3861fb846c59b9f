# CARMEN on its own training distribution: single layers at 2, 8 and 14 km (r0 = 0.12 m), beside
# the linear MMSE estimator learned on the same training set.
name: single_layers
frames: 1000
seed: 2021
cases:
  - ../sim/single_layer_2km.yaml
  - ../sim/single_layer_8km.yaml
  -