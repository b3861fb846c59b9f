#!/usr/bin/python3
"""Scaled-down copies of the design study's configuration files, for
`scripts/carmen_study.sh --smoke` (ctest carmen_study_smoke): the same cases, entries, pairs and
sweeps as the full study, on a few frames each, so that every stage and the report writer run
in seconds. Paths in the copies are made absolute (the copies live elsewhere); frame counts and
search grids shrink by the rules below; nothing else changes.
Usage: scripts/study_smoke.py SRC_CONFIGS DST FILE...   (FILE relative to SRC_CONFIGS)
"""
import os
import sys

import yaml

# Frame counts: the key's new value wherever it appears (a linear_prior entry simulating a
# training scenario gets frames_per_case even where it has none: the scenario's own is large).
SIZES = {"frames": 20, "learn_frames": 250, "calibration_frames": 300, "frames_per_case": 2,
         "psf_frames": 10, "convergence_frames": [200]}
# Where a file needs more (the quantisation study's own minimum of test frames).
FILE_SIZES = {"qstudy/default.yaml": {"frames": 100}}
# Search grids and sweeps: keep this many of the list's last elements (a sweep's widest formats,
# which pass, stay).
KEEP_LAST = {"altitude_sets": 2, "pitches_m": 1, "conditionings": 2, "table": 2, "interp": 1,
             "accumulators": 2, "input": 2, "w1": 2, "act_in": 2, "act_out": 2, "w2": 2,
             "output": 2}


def shrink(node, src_dir, sizes):
    if isinstance(node, dict):
        out = {"frames_per_case": sizes["frames_per_case"]} if "training" in node else {}
        for k, v in node.items():
            if k in sizes and not isinstance(v, dict):
                out[k] = sizes[k]
            elif k in KEEP_LAST and isinstance(v, list):
                out[k] = [shrink(x, src_dir, sizes) for x in v[-KEEP_LAST[k]:]]
            else:
                out[k] = shrink(v, src_dir, sizes)
        return out
    if isinstance(node, list):
        return [shrink(x, src_dir, sizes) for x in node]
    if isinstance(node, str) and not os.path.isabs(node):
        path = os.path.join(src_dir, node)
        if os.path.exists(path):
            return os.path.abspath(path)
    return node


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    src, dst = sys.argv[1], sys.argv[2]
    for name in sys.argv[3:]:
        path = os.path.join(src, name)
        with open(path) as f:
            text = shrink(yaml.safe_load(f), os.path.dirname(path),
                          {**SIZES, **FILE_SIZES.get(name, {})})
        target = os.path.join(dst, name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        with open(target + ".tmp", "w") as f:
            f.write(f"# {path} scaled down by scripts/study_smoke.py\n")
            yaml.safe_dump(text, f, sort_keys=False)
        os.replace(target + ".tmp", target)


if __name__ == "__main__":
    main()
