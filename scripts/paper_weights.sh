# Sourced by the report scripts: makes sure the paper-trained CARMEN (scripts/reproduce_paper.sh's
# build/carmen/carmen_paper.json) exists, training it first (about 5 minutes on 2 cores) if not.
# Needs $here (the source tree) and $carmen (the built CLI); sets $weights.
weights="$here/build/carmen/carmen_paper.json"
if [ ! -f "$weights" ]; then
  mkdir -p "$here/build/carmen" "$here/build/paper"
  echo "== training CARMEN on the paper's training set (weights missing)" >&2
  "$carmen" simulate --quiet --config "$here/configs/training/carmen_paper.yaml" \
    --out "$here/build/paper/train_1000.ds"
  "$carmen" train --quiet --data "$here/build/paper/train_1000.ds" --epochs 200 --out "$weights"
fi
