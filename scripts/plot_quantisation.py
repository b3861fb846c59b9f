#!/usr/bin/python3
"""PNG plots of a `carmen qstudy` output directory: the worst-case WFE increase (+2 sigma) of
the quantised network against bits, one curve per tensor, with the two thresholds; and the
sigmoid options against their table entries. Usage: scripts/plot_quantisation.py DIR
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

TENSORS = ["input", "w1", "act_in", "act_out", "w2", "output"]


def finish(fig, ax, xlabel, title, path):
    """Log WFE axis, labels, grid and legend; writes the PNG."""
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("worst WFE increase over the cases, +2 sigma (nm)")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(out_dir):
    with open(os.path.join(out_dir, "quantisation.json")) as f:
        study = json.load(f)
    points = [p for p in study["points"] if "infeasible" not in p]
    floats = [c["wfe_nm"] for c in study["float"].values()]
    absolute = study["thresholds"]["absolute_nm"]
    relative_nm = study["thresholds"]["relative"] * min(floats)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for t in TENSORS:
        pts = sorted((p["value"], max(p["worst_increase_upper_nm"], 1e-4))
                     for p in points if p["sweep"] == t)
        if pts:
            ax.plot([x for x, _ in pts], [y for _, y in pts], "o-", label=t, ms=3)
    ax.axhline(absolute, color="k", ls="--", lw=0.8, label=f"{absolute:g} nm")
    ax.axhline(relative_nm, color="k", ls=":", lw=0.8,
               label=f"{100 * study['thresholds']['relative']:g}% of the smallest float WFE")
    finish(fig, ax, "bits (the other tensors at the 20-bit base)",
           "CARMEN quantisation: WFE increase against width",
           os.path.join(out_dir, "quantisation_bits.png"))

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for method, marker in (("table", "o-"), ("interp", "s-")):
        pts = sorted((p["sigmoid"]["size"], max(p["worst_increase_upper_nm"], 1e-4))
                     for p in points if p["sweep"] == "sigmoid"
                     and p["sigmoid"]["method"] == method)
        if pts:
            ax.plot([x for x, _ in pts], [y for _, y in pts], marker, label=method, ms=3)
    plan = [p for p in points if p["sweep"] == "sigmoid" and p["sigmoid"]["method"] == "plan"]
    if plan:
        ax.axhline(max(plan[0]["worst_increase_upper_nm"], 1e-4), color="C2", lw=1.2,
                   label="PLAN (no table)")
    ax.axhline(absolute, color="k", ls="--", lw=0.8, label=f"{absolute:g} nm")
    ax.set_xscale("log", base=2)
    finish(fig, ax, "table bins", "CARMEN quantisation: sigmoid options",
           os.path.join(out_dir, "quantisation_sigmoid.png"))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
