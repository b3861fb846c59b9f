# The embedded default scenario (compiled into carmen): atm2, the paper's median La Palma
# profile, on the CANARY-like system with the built-in defaults (4.2 m, 7x7 SH, three NGS on a
# 30 arcsec ring, geometric slopes). Used when `carmen simulate` gets no --config.
name: default_atm2
seed: 1
frames: 2000
atmosphere:
  r0_m: 0.12
  L0_m: 30
  layers:
