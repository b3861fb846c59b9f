#!/usr/bin/env bash
# Regenerates the fuzz targets' fixtures and seed corpora (host/fuzz/fixtures, host/fuzz/corpus)
# with carmen itself. Usage: scripts/fuzz_seeds.sh [build dir]   (default ./build, carmen built)
#
# From host/fuzz/fixtures/tiny.yaml, tiny_precision.yaml and tiny_eval.yaml: a dataset, weights
# trained on it (4 hidden neurons), their network quantised on 2 lanes, its test vectors and an
# evaluation shard; the fixtures the targets read (tiny.ds, tiny.json, net/) are replaced. Every
# corpus file but the regression seeds (regress-*, inputs that once found a bug; the manifest's
# are made again below) is rewritten: the shipped configs, the files above, and a truncated copy
# of each of those.
# Run it when a format changes (a fuzz test aborts with "regenerate: scripts/fuzz_seeds.sh").
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$(cd "${1:-$here/build}" && pwd)"
carmen="$build/host/carmen"
fixtures="$here/host/fuzz/fixtures"
corpus="$here/host/fuzz/corpus"
configs="$here/configs"
[ -x "$carmen" ] || { echo "fuzz_seeds.sh: no $carmen (build it first)" >&2; exit 2; }

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cp "$fixtures"/tiny.yaml "$fixtures"/tiny_precision.yaml "$fixtures"/tiny_eval.yaml "$work"/
(
  cd "$work"
  "$carmen" simulate --config tiny.yaml --out tiny.ds --quiet
  "$carmen" train --data tiny.ds --out tiny.json --hidden 4 --epochs 3 --validation 0.25 --quiet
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
         "$fixtures"/tiny.yaml; do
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
# ROM images: the width, signedness and depth the manifest gives each, as 10 bytes before the
# file (fuzz_rom.cpp), one seed per image and format.
python3 - "$work/net" "$corpus" <<'EOF'
import json, pathlib, struct, sys
net, corpus = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
for img in json.loads((net / "manifest.json").read_text())["images"]:
    prefix = struct.pack("<BBQ", img["width"] - 1, int(img["signed"]), img["depth"])
    for ext, entry in img["files"].items():
        data = (net / entry["file"]).read_bytes()
        (corpus / f"rom_{ext}" / entry["file"]).write_bytes(prefix + data)
EOF
# The manifest's regression seeds: the fixture's manifest with one field changed (they hold its
# checksums, so they are made again with it). Each once found a bug: key path, value.
python3 - "$work/net/manifest.json" "$corpus/manifest" <<'EOF'
import json, pathlib, sys
manifest, out = json.loads(pathlib.Path(sys.argv[1]).read_text()), pathlib.Path(sys.argv[2])
recipes = {
    "regress-shape-not-held": (["architecture", "inputs"], 2**30),
}
for name, (path, value) in recipes.items():
    m = json.loads(json.dumps(manifest))
    node = m
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    (out / name).write_text(json.dumps(m, indent=1) + "\n")
EOF
# A truncated copy (half the bytes) of every generated seed.
for t in "${targets[@]}"; do
  for f in "$corpus/$t"/*; do
    case "$(basename "$f")" in regress-*|truncated-*) continue ;; esac
    size=$(stat -c %s "$f")
    head -c $((size / 2)) "$f" > "$corpus/$t/truncated-$(basename "$f")"
  done
done
echo "fuzz_seeds.sh: fixtures in $fixtures, seeds in $corpus" >&2
