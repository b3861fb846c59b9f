#!/usr/bin/env bash
# Regenerates the fuzz targets' fixtures and seed corpora (host/fuzz/fixtures, host/fuzz/corpus)
# with carmen itself. Usage: scripts/fuzz_seeds.sh [build dir]   (default ./build, carmen and
# the fuzz targets built)
#
# From host/fuzz/fixtures/tiny.yaml, tiny_precision.yaml and tiny_eval.yaml: a dataset, weights
# trained on it (4 hidden neurons), their network quantised on 2 lanes, its test vectors, an
# evaluation shard and the scenario as a dataset stores it (JSON); the fixtures the targets read
# (tiny.ds, tiny.json, net/) are replaced. Every corpus file but the regression seeds (regress-*,
# inputs that once found a bug; the manifest's are made again from the new manifest) is
# rewritten: the shipped configs, the files above, the ROM images (scripts/fuzz_variants.py),
# then of the candidates fuzz_variants.py derives (retyped fields, integer limits, truncated
# copies) those that add coverage to a target (libFuzzer -merge=1), under their own names.
# A candidate that crashes a target is a bug: it is kept in BUILD/host/fuzz/seed_findings/ and
# the script ends with status 1.
# Run it when a format changes (a fuzz test aborts with "regenerate: scripts/fuzz_seeds.sh").
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(cd "${1:-$here/build}" && pwd)"
carmen="$build/host/carmen"
bin="$build/host/fuzz/bin"
fixtures="$here/host/fuzz/fixtures"
corpus="$here/host/fuzz/corpus"
configs="$here/configs"
[ -x "$carmen" ] || { echo "fuzz_seeds.sh: no $carmen (build it first)" >&2; exit 2; }
[ -d "$bin" ] || { echo "fuzz_seeds.sh: no fuzz targets in $bin (build them first)" >&2; exit 2; }

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cp "$fixtures"/tiny.yaml "$fixtures"/tiny_precision.yaml "$fixtures"/tiny_eval.yaml "$work"/
(
  cd "$work"
  "$carmen" simulate --config tiny.yaml --out tiny.ds --quiet
  "$carmen" info tiny.ds --scenario > tiny_scenario.json
  "$carmen" train --data tiny.ds --out tiny.json --hidden 4 --epochs 3 --validation 0.25 \
    --quiet 2>/dev/null
  "$carmen" quantize --weights tiny.json --precision tiny_precision.yaml --lanes 2 --out net \
    >/dev/null
  "$carmen" vectors --net net --frames 10 --config tiny.yaml --out tiny.vec >/dev/null
  "$carmen" evaluate --config tiny_eval.yaml --shard 1/2 --out shard --quiet
)
rm -rf "$fixtures/net"
cp -r "$work/net" "$fixtures/net"
cp "$work/tiny.ds" "$work/tiny.json" "$fixtures/"

# One corpus per target of host/fuzz/CMakeLists.txt.
targets=($(sed -n '/^set(CARMEN_FUZZ_TARGETS/,/)/p' "$here/host/fuzz/CMakeLists.txt" |
           sed 's/set(CARMEN_FUZZ_TARGETS//; s/)//'))
for t in "${targets[@]}"; do
  mkdir -p "$corpus/$t"
  find "$corpus/$t" -type f ! -name 'regress-*' -delete
done
seed() {  # target, file[, name]
  cp "$2" "$corpus/$1/${3:-$(basename "$2")}"
}
for f in "$configs"/default.yaml "$configs"/sim/*.yaml "$configs"/training/*.yaml \
         "$fixtures"/tiny.yaml "$work"/tiny_scenario.json; do
  seed scenario "$f"
done
for f in "$configs"/eval/*.yaml; do seed evaluation "$f"; done
for f in "$configs"/qstudy/*.yaml; do seed qstudy "$f"; done
for f in "$configs"/run/*.yaml; do seed run "$f"; done
for f in "$configs"/precision/*.yaml "$fixtures"/tiny_precision.yaml; do seed precision "$f"; done
seed devices "$configs"/devices.yaml
seed dataset "$work"/tiny.ds
seed weights "$work"/tiny.json
seed manifest "$work"/net/manifest.json
seed vectors "$work"/tiny.vec
# The shard: shard.json, a NUL, shard.bin (fuzz_shard.cpp).
{ cat "$work"/shard/shard.json; printf '\0'; cat "$work"/shard/shard.bin; } > "$corpus/shard/eval_1of2"

candidates="$work/candidates"
python3 "$here/scripts/fuzz_variants.py" "$fixtures/net" "$corpus" "$candidates"
mkdir -p "$work/merged"
findings="$build/host/fuzz/seed_findings"
rm -rf "$findings"
for t in "${targets[@]}"; do
  [ -d "$candidates/$t" ] || continue
  # Into a copy of the corpus, the candidates that add coverage to it, named by their SHA-1.
  merged="$work/merged/$t"
  cp -r "$corpus/$t" "$merged"
  # A candidate that crashes is left out of the merge and kept in $findings for fixing.
  mkdir -p "$findings/$t"
  "$bin/fuzz_$t" -merge=1 -timeout=10 -malloc_limit_mb=512 -rss_limit_mb=2048 \
    -artifact_prefix="$findings/$t/" "$merged" "$candidates/$t" >"$work/merge_$t.log" 2>&1 ||
    { cat "$work/merge_$t.log" >&2; exit 1; }
  # Those back into the corpus under their own names.
  python3 - "$merged" "$corpus/$t" "$candidates/$t" <<'EOF'
import hashlib, pathlib, sys
merged, corpus, candidates = (pathlib.Path(a) for a in sys.argv[1:4])
names = {hashlib.sha1(f.read_bytes()).hexdigest(): f.name for f in candidates.iterdir()}
base = {hashlib.sha1(f.read_bytes()).hexdigest() for f in corpus.iterdir()}
for f in merged.iterdir():
    if f.name in names and f.name not in base:
        (corpus / names[f.name]).write_bytes(f.read_bytes())
EOF
done
for t in "${targets[@]}"; do
  echo "fuzz_seeds.sh: $t: $(ls "$corpus/$t" | wc -l) seeds, $(du -sb "$corpus/$t" | cut -f1) bytes"
done >&2
found="$(find "$findings" -type f | wc -l)"
if [ "$found" -gt 0 ]; then
  echo "fuzz_seeds.sh: $found candidates crash a target (bugs to fix), in $findings/<target>/" >&2
  exit 1
fi
