# The fuzz fixtures' scenario (scripts/fuzz_seeds.sh): a system small enough that its dataset,
# weights, network and vectors are seeds of a few kilobytes. 2x2 subapertures and one guide
# star: 8 slopes.
name: tiny
seed: 7
frames: 16
telescope: {diameter_m: 4.2, obscuration: 0.0, n