# One layer at 8 km, r0 = 0.12 m, L0 = 30 m: a profile like CARMEN's training frames, to see
# the network on its own training distribution (the training altitudes are 100.6 m apart).
name: single_layer_8km
