# The fuzz fixtures' scenario (scripts/fuzz_seeds.sh): a system small enough that its dataset,
# weights, network and vectors are seeds of a few kilobytes. 2x2 subapertures and one guide
# star: 8 slopes.
name: tiny
seed: 7
frames: 16
telescope: {diameter_m: 4.2, obscuration: 0.0, nsub: 2, pixels_per_subap: 4}
asterism:
  guide_stars: [{x_arcsec: 0, y_arcsec: 10}]
  target: {x_arcsec: 0, y_arcsec: 0}
psf: {padding: 2}
atmosphere:
  r0_m: 0.12
  L0_m: 30
  layers:
    - {altitude_m: 0, fraction: 0.7, wind_speed_mps: 7.5}
    - {altitude_m: 5000, fraction: 0.3}
