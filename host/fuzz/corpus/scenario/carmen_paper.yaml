# CARMEN's training set (paper, sec. 3.1): one turbulent layer placed at 155 altitudes evenly
# spaced from 0 to 15500 m, 1000 random screens each, r0 = 0.12 m, L0 = 30 m.
# Note: the paper says "155 altitudes ranging from 0 m to 15500 m with 150 m resolution", which
# cannot all hold: 155 evenly spaced altitudes over 0-15500 m are 100.6 m apart (and 150 m
# steps would give 104 altitudes). We keep the 155 altitudes and the 0-15500 m range.
name: carmen_paper
seed: 12
frames: 1000            # screens per altitude: 155,000 frames in all
telescope: ../telescope/wht.yaml
asterism: ../asterism/canary_ring30.yaml
wfs: ../wfs/shwfs_7x7.yaml
atmosphere:
  r0_m: 0.12
  L0_m: 30
  single_layer_sweep:
    altitude_start_m: 0
    altitude_stop_m: 15500
    count: 155
