# A prior of random multi-layer profiles (issue 15's design study): 300 profiles of 200 frames
# each, 60,000 frames in all, through the noiseless geometric WFS. The distribution of the
# profiles is in configs/atmosphere/prior_multi.yaml.
name: prior_multi
seed: 21
frames: 200             # frames per profile
telescope: ../telescope/wht.yaml
asterism: ../asterism/canary_ring30.yaml
wfs: ../wfs/shwfs_7x7.yaml
atmosphere: ../atmosphere/prior_multi.yaml
