#!/usr/bin/env python3
"""The derived seeds of the fuzz corpora (scripts/fuzz_seeds.sh runs it after carmen made the
fixtures). Into CORPUS_DIR/<target>/: the ROM images with the prefix fuzz_rom.cpp reads, and
the manifest's regression seeds. Into CANDIDATES_DIR/<target>/, for fuzz_seeds.sh to keep those
that add coverage: variants of the JSON seeds with a field of the wrong type or at an integer
limit (mutations libFuzzer rarely makes on its own: it flips bytes, it does not retype a value),
and a truncated copy of every seed.

Usage: fuzz_variants.py NET_DIR CORPUS_DIR CANDIDATES_DIR
"""
import json
import pathlib
import struct
import sys

# Values at the limits of the integer types the readers convert to.
LIMITS = [-1, 2**31 - 1, 2**63 - 1, 2**64 - 1]
# The manifest's regression seeds: one field changed; each once found a bug.
MANIFEST_REGRESSIONS = {
    "regress-shape-not-held": (["architecture", "inputs"], 2**30),
    "regress-groups-overflow": (["architecture", "hidden"], 2**31 - 1),
    "regress-sigmoid-range": (["sigmoid", "range_log2"], 2**31 - 1),
    "regress-dropped-bits-negative": (["accumulator_dropped_bits", "layer1"], -1),
    "regress-dropped-bits-too-many": (["accumulator_dropped_bits", "layer2"], 2**31 - 1),
}


def retyped(value):
    """A value of another JSON type than `value`'s."""
    if isinstance(value, (int, float)):  # bool too
        return "7"
    if isinstance(value, str):
        return 7
    if isinstance(value, list):
        return {}
    if isinstance(value, dict):
        return []
    return 0


def set_at(doc, path, value):
    """A deep copy of `doc` with the value at `path` (keys) replaced."""
    out = json.loads(json.dumps(doc))
    node = out
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return out


def fields(doc, depth=2, prefix=()):
    """The key paths of the objects' members, `depth` levels down (not into arrays)."""
    for key, value in doc.items():
        yield prefix + (key,), value
        if isinstance(value, dict) and depth > 1:
            yield from fields(value, depth - 1, prefix + (key,))


def json_variants(doc):
    """(name, document): every field retyped, and every integer field at each limit."""
    for path, value in fields(doc):
        name = ".".join(path)
        yield f"retyped-{name}", set_at(doc, list(path), retyped(value))
        if isinstance(value, int) and not isinstance(value, bool):
            for limit in LIMITS:
                yield f"limit-{name}={limit}", set_at(doc, list(path), limit)


def write_json_variants(text, out, wrap=lambda text: text.encode()):
    """Into `out`, the variants of the JSON document `text`, each as wrap(its JSON text)."""
    out.mkdir(parents=True, exist_ok=True)
    for name, variant in json_variants(json.loads(text)):
        (out / f"mutated-{name}").write_bytes(wrap(json.dumps(variant)))


def dataset_wrapper(data):
    """The dataset's header JSON, and a function putting a JSON text back in its place (the
    file: 8 bytes of magic, uint32 version, uint32 reserved, uint64 length of the JSON, the
    JSON, the frames; host/src/dataset.cpp)."""
    length = struct.unpack("<Q", data[16:24])[0]
    header, body = data[24:24 + length].decode(), data[24 + length:]
    return header, lambda text: data[:16] + struct.pack("<Q", len(text.encode())) + \
        text.encode() + body


def rom_seeds(net, corpus, manifest):
    """Every image in every format, after the width, signedness and depth its manifest gives it
    as the 10 bytes fuzz_rom.cpp reads."""
    for img in manifest["images"]:
        prefix = struct.pack("<BBQ", img["width"] - 1, int(img["signed"]), img["depth"])
        for ext, entry in img["files"].items():
            data = (net / entry["file"]).read_bytes()
            (corpus / f"rom_{ext}" / entry["file"]).write_bytes(prefix + data)


def main():
    net, corpus, candidates = (pathlib.Path(a) for a in sys.argv[1:4])
    manifest = json.loads((net / "manifest.json").read_text())
    rom_seeds(net, corpus, manifest)
    for name, (path, value) in MANIFEST_REGRESSIONS.items():
        (corpus / "manifest" / name).write_text(json.dumps(set_at(manifest, path, value),
                                                           indent=1) + "\n")
    write_json_variants((net / "manifest.json").read_text(), candidates / "manifest")
    write_json_variants((corpus / "weights" / "tiny.json").read_text(), candidates / "weights")
    header, wrap = dataset_wrapper((corpus / "dataset" / "tiny.ds").read_bytes())
    write_json_variants(header, candidates / "dataset", wrap)
    shard = (corpus / "shard" / "eval_1of2").read_bytes()
    cut = shard.index(b"\0")
    write_json_variants(shard[:cut].decode(), candidates / "shard",
                        lambda text: text.encode() + shard[cut:])
    for seed in sorted(corpus.glob("*/*")):
        if not seed.name.startswith("regress-"):
            data = seed.read_bytes()
            (candidates / seed.parent.name).mkdir(parents=True, exist_ok=True)
            (candidates / seed.parent.name / f"truncated-{seed.name}").write_bytes(
                data[:len(data) // 2])


if __name__ == "__main__":
    main()
