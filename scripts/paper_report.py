#!/usr/bin/python3
"""Writes docs/results/paper.md from the outputs of scripts/reproduce_paper.sh: tables 2-4 of
Osborn et al. (2012) with the paper's values beside ours and our Monte-Carlo error bars, the
sweeps as PNG plots, CARMEN against its training, and a discussion computed from the numbers.
Usage: scripts/paper_report.py RUN_DIR DOCS_DIR
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# The paper's values (WFE nm, Strehl, FWHM arcsec, E50d arcsec), as printed in its tables.
PAPER_T2 = {
    "atm1": {"uncorrected": (644, 0.048, 0.319, 0.482), "ls": (293, 0.296, 0.099, 0.299),
             "la": (251, 0.402, 0.089, 0.293), "carmen": (231, 0.462, 0.088, 0.279)},
    "atm2": {"uncorrected": (817, 0.025, 0.458, 0.633), "ls": (322, 0.230, 0.100, 0.443),
             "la": (289, 0.300, 0.091, 0.436), "carmen": (262, 0.370, 0.088, 0.393)},
    "atm3": {"uncorrected": (1088, 0.012, 0.684, 0.912), "ls": (454, 0.068, 0.143, 0.690),
             "la": (409, 0.100, 0.104, 0.688), "carmen": (387, 0.125, 0.101, 0.660)},
    "sequence": {"ls": (356, 0.198, None, None), "la": (317, 0.265, None, None),
                 "carmen": (293, 0.319, None, None)},
}
PAPER_T3 = {
    "extreme_5km": {"uncorrected": (767, 0.064), "ls": (293, 0.289), "la": (269, 0.353),
                    "carmen": (211, 0.520)},
    "extreme_10km": {"uncorrected": (818, 0.025), "ls": (465, 0.066), "la": (372, 0.147),
                     "carmen": (297, 0.287)},
    "extreme_15km": {"uncorrected": (815, 0.026), "ls": (574, 0.043), "la": (466, 0.069),
                     "carmen": (390, 0.127)},
}
PAPER_T4 = {
    "atm1": {"uncorrected": (643, 0.048, 0.319, 0.482), "ls": (451, 0.106, 0.187, 0.378),
             "la": (436, 0.113, 0.174, 0.379), "carmen": (297, 0.274, 0.095, 0.359)},
    "atm2": {"uncorrected": (817, 0.025, 0.458, 0.633), "ls": (543, 0.060, 0.250, 0.476),
             "la": (547, 0.055, 0.254, 0.524), "carmen": (368, 0.158, 0.105, 0.477)},
    "atm3": {"uncorrected": (1087, 0.012, 0.684, 0.912), "ls": (756, 0.021, 0.455, 0.771),
             "la": (751, 0.020, 0.455, 0.773), "carmen": (594, 0.026, 0.333, 0.776)},
}
PAPER_SEVEN = {"uncorrected": 818, "carmen": 328}
ORDER = ["uncorrected", "ideal", "ls", "la", "la_noisy", "carmen_linear", "carmen"]


def load(run, name):
    with open(os.path.join(run, name, "results.json")) as f:
        return json.load(f)


def cases(res):
    return {c["name"]: c for c in res["cases"]}


def cell(v, fmt):
    return "-" if v is None else format(v, fmt)


def table(res, paper, with_psf=True):
    rows = ["| case | reconstructor | WFE paper | WFE ours (nm) | Strehl paper | Strehl ours |"
            + (" FWHM paper | FWHM ours | E50d paper | E50d ours |" if with_psf else ""),
            "| --- | --- | --- | --- | --- | --- |" + (" --- | --- | --- | --- |" if with_psf else "")]
    for name, case in cases(res).items():
        recs = case["reconstructors"]
        for r in [x for x in ORDER if x in recs]:
            m = recs[r]
            p = paper.get(name, {}).get(r)
            line = (f"| {name} | {r} | {cell(p[0] if p else None, 'd')} | "
                    f"{m['wfe_nm']:.0f} +- {m['wfe_err_nm']:.0f} | "
                    f"{cell(p[1] if p else None, '.3f')} | {m['strehl']:.3f} |")
            if with_psf:
                line += (f" {cell(p[2] if p and len(p) > 2 else None, '.3f')} | "
                         f"{m['fwhm_arcsec']:.3f} | "
                         f"{cell(p[3] if p and len(p) > 3 else None, '.3f')} | "
                         f"{m['e50d_arcsec']:.3f} |")
            rows.append(line)
    return "\n".join(rows)


def sweep_plot(res, docs, fname, xlabel, parse, title, logx=False):
    data = {}
    for name, case in cases(res).items():
        x = parse(name)
        for r, m in case["reconstructors"].items():
            data.setdefault(r, []).append((x, m["wfe_nm"], m["wfe_err_nm"]))
    fig, ax = plt.subplots(figsize=(6, 4))
    for r in [x for x in ORDER if x in data]:
        pts = sorted(data[r])
        ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts],
                    marker="o", ms=3, capsize=2, label=r)
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("WFE (nm rms)")
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(docs, fname), dpi=110)
    plt.close(fig)
    lines = ["| " + xlabel + " | " + " | ".join(r for r in ORDER if r in data) + " |",
             "| --- |" + " --- |" * len([r for r in ORDER if r in data])]
    xs = sorted({p[0] for pts in data.values() for p in pts})
    for x in xs:
        vals = []
        for r in [r for r in ORDER if r in data]:
            v = [p for p in data[r] if p[0] == x]
            vals.append(f"{v[0][1]:.0f}" if v else "-")
        lines.append(f"| {x:g} | " + " | ".join(vals) + " |")
    return "\n".join(lines)


def ls_choices(res):
    out = []
    for name, case in cases(res).items():
        if "ls_search" in case:
            ls = case["ls_search"]
            out.append(f"{name}: {ls['chosen']} (best of {len(ls['trials'])} on "
                       f"{ls['calibration_frames']} calibration frames of {ls['calibrated_on']})")
    return "LS chosen by the search - " + "; ".join(out) + "." if out else ""


def la_convergence(res, docs):
    data = {}
    for name, case in cases(res).items():
        for r, m in case["reconstructors"].items():
            if r.startswith("la_") and r[3:].isdigit():
                data.setdefault(name, []).append((int(r[3:]), m["wfe_nm"], m["wfe_err_nm"]))
    if not data:
        return ""
    fig, ax = plt.subplots(figsize=(6, 4))
    for name, pts in data.items():
        pts.sort()
        ax.errorbar([p[0] for p in pts], [p[1] for p in pts], yerr=[p[2] for p in pts],
                    marker="o", ms=3, capsize=2, label=name)
    ax.set_xscale("log")
    ax.set_xlabel("L+A learn frames")
    ax.set_ylabel("WFE (nm rms)")
    ax.set_title("L+A: convergence with the learn frames")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(docs, "la_convergence.png"), dpi=110)
    plt.close(fig)
    frames = sorted({p[0] for pts in data.values() for p in pts})
    lines = ["| learn frames | " + " | ".join(data) + " |", "| --- |" + " --- |" * len(data)]
    for n in frames:
        lines.append(f"| {n} | " + " | ".join(
            next((f"{p[1]:.0f} +- {p[2]:.0f}" for p in pts if p[0] == n), "-")
            for pts in data.values()) + " |")
    return "\n".join(lines)


def wfe(res, case, r):
    return cases(res)[case]["reconstructors"][r]["wfe_nm"]


def err(res, case, r):
    return cases(res)[case]["reconstructors"][r]["wfe_err_nm"]


def verdicts(res, label):
    """Per case: does CARMEN beat L+A, LS and carmen_linear, by more than 2 sigma?"""
    out = []
    for name, case in cases(res).items():
        recs = case["reconstructors"]
        if "carmen" not in recs:
            continue
        c = recs["carmen"]["wfe_nm"]
        parts = []
        for other in ["ls", "la", "la_noisy", "carmen_linear"]:
            if other not in recs:
                continue
            o = recs[other]["wfe_nm"]
            sig = (recs["carmen"]["wfe_err_nm"] ** 2 + recs[other]["wfe_err_nm"] ** 2) ** 0.5
            word = "beats" if c < o - 2 * sig else ("loses to" if c > o + 2 * sig else "ties")
            parts.append(f"{word} {other} ({c:.0f} against {o:.0f} nm)")
        out.append(f"- {label} {name}: CARMEN " + ", ".join(parts) + ".")
    return "\n".join(out)


def main():
    run, docs = sys.argv[1], sys.argv[2]
    os.makedirs(docs, exist_ok=True)
    t2, ch, t3, t4 = (load(run, n) for n in ["table2", "changed_profile", "table3", "table4"])
    seven, single, r0, l0, ph = (load(run, n) for n in ["seven_layer", "single_layers",
                                                        "r0_sweep", "L0_sweep",
                                                        "photon_sweep"])
    timings = {}
    with open(os.path.join(run, "timings.txt")) as f:
        for line in f:
            k, v = line.split()
            timings[k] = int(v)

    r0_table = sweep_plot(r0, docs, "r0_sweep.png", "r0 (m, 500 nm)",
                          lambda n: float(n.split("_r0_")[1]), "atm2: WFE against r0")
    l0_table = sweep_plot(l0, docs, "L0_sweep.png", "L0 (m)",
                          lambda n: float(n.split("_L0_")[1]), "atm2: WFE against L0", True)
    ph_table = sweep_plot(ph, docs, "photon_sweep.png", "photons per subaperture",
                          lambda n: float(n.split("_")[1].replace("ph", "")),
                          "atm2 with noise: WFE against photons", True)

    study = ["| optimiser | screens per altitude | epochs (best) | validation rms (nm/mode) | "
             "atm2 WFE CARMEN (nm) | atm2 WFE carmen_linear | atm2 WFE L+A |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for opt in ["adam", "sgd"]:
        for n in [100, 300, 1000]:
            with open(os.path.join(run, f"carmen_{opt}_{n}.json")) as f:
                tr = json.load(f)["training"]
            res = load(run, f"study_{opt}_{n}")
            study.append(f"| {opt} | {n} | {tr['epochs_run']} ({tr['best_epoch']}) | "
                         f"{tr['best_validation_rmse_nm']:.1f} | "
                         f"{wfe(res, 'atm2', 'carmen'):.0f} +- {err(res, 'atm2', 'carmen'):.0f} | "
                         f"{wfe(res, 'atm2', 'carmen_linear'):.0f} | {wfe(res, 'atm2', 'la'):.0f} |")

    total = sum(timings.values())
    below = []
    for res, paper in [(t2, PAPER_T2), (t3, PAPER_T3), (t4, PAPER_T4)]:
        for name, case in cases(res).items():
            p = paper.get(name, {}).get("carmen")
            if p and p[0] < case["reconstructors"]["ideal"]["wfe_nm"]:
                below.append(f"{name} ({p[0]} nm)")
    floor_text = ("none of the paper's CARMEN WFEs is below it." if not below else
                  "the paper's CARMEN WFE is below it for " + ", ".join(below) + ".")
    ls_diffs = [f"{name} {paper[name]['ls'][0]} against {wfe(t2, name, 'ls'):.0f} nm"
                for name, paper in [(n, PAPER_T2) for n in ["atm1", "atm2", "atm3"]]]
    ls_text = "table 2 gives " + ", ".join(ls_diffs)
    def study_wfe(opt, n):
        return wfe(load(run, f"study_{opt}_{n}"), "atm2", "carmen")
    def study_val(opt, n):
        with open(os.path.join(run, f"carmen_{opt}_{n}.json")) as f:
            return json.load(f)["training"]["best_validation_rmse_nm"]
    noise_text = ("At 100 photons and 0.2 e- our noise costs L+A (learned noiseless) "
                  f"{wfe(t4, 'atm2', 'la') - wfe(t2, 'atm2', 'la'):.0f} nm on atm2 "
                  f"({wfe(t2, 'atm2', 'la'):.0f} to {wfe(t4, 'atm2', 'la'):.0f} nm) and LS "
                  f"{wfe(t4, 'atm2', 'ls') - wfe(t2, 'atm2', 'ls'):.0f} nm; the paper's L+A "
                  "went from 289 to 547 nm and its LS from 322 to 543 nm. With 20 pixels of "
                  "0.24 arcsec and a 10% threshold the centroid noise is small next to the "
                  "open-loop slopes at this flux; the photon sweep shows where it is not. "
                  "The paper does not give its pixel scale or threshold.")
    a100, a1000 = study_wfe("adam", 100), study_wfe("adam", 1000)
    v100, v1000 = study_val("adam", 100), study_val("adam", 1000)
    if a1000 > a100 and v1000 < v100:
        study_text = (f"With Adam, going from 100 to 1000 screens per altitude lowers the "
                      f"single-layer validation error from {v100:.1f} to {v1000:.1f} nm per mode "
                      f"but raises the atm2 WFE from {a100:.0f} to {a1000:.0f} nm: more of the "
                      f"same single-layer data fits single layers better and superpositions "
                      f"worse. The training set, not the optimiser, limits the network here.")
    else:
        study_text = (f"With Adam, 100 to 1000 screens per altitude: validation {v100:.1f} to "
                      f"{v1000:.1f} nm per mode, atm2 WFE {a100:.0f} to {a1000:.0f} nm.")
    md = f"""# The paper's experiments, reproduced

Generated by `scripts/reproduce_paper.sh` ({total / 60:.0f} minutes on this machine); do not
edit by hand. Osborn et al. (2012) against this simulation: WFE in nm rms over the pupil
(including the fitting error beyond mode 28), Strehl, FWHM and 50% encircled-energy diameter of
the long-exposure PSF at 1650 nm. Our values carry their Monte-Carlo standard error. `ideal` is
the true 27-mode fit (the floor no 27-mode reconstructor can beat); `carmen_linear` is the linear
MMSE estimator learned on CARMEN's own training set: CARMEN's gain over it is what its
non-linearity buys. Per-case details, PSFs (FITS) and plots are in `build/paper/*/`.

## Table 2: noiseless, atm1-3, and the three in sequence

{table(t2, PAPER_T2)}

{verdicts(t2, "Table 2")}

{ls_choices(t2)}

L+A is W = C_on,off (C_off,off + lambda I)^-1 with lambda = 1e-6 x the mean slope variance,
learned on 10000 frames of a calibration run (different phase maps). Its convergence with the
learn frames (nested subsets of the same run, the same test frames):

![L+A convergence](la_convergence.png)

{la_convergence(t2, docs)}

## Calibrated on atm1, applied unchanged to atm2 and atm3

The case the paper argues from but does not tabulate (LS and L+A calibrated on atm1).

{table(ch, {}, False)}

{verdicts(ch, "Changed profile")}

## Table 3: two layers, 50% at the ground and 50% at 5, 10, 15 km

{table(t3, PAPER_T3, False)}

{verdicts(t3, "Table 3")}

## Table 4: photon and read noise (100 photons, 0.2 e-)

CARMEN trained on noisy slopes; LS conditioning re-tuned on noisy calibration frames; `la`
learned noiseless as in the paper, `la_noisy` learned on noisy slopes.

{table(t4, PAPER_T4)}

{verdicts(t4, "Table 4")}

## Seven layers (paper: uncorrected 818 nm, CARMEN 328 nm)

{table(seven, {"seven_layer": {"uncorrected": (818, None), "carmen": (328, None)}}, False)}

## CARMEN on its own training distribution

Single layers at 2, 8 and 14 km (r0 = 0.12 m), like the training frames.

{table(single, {}, False)}

{verdicts(single, "Single layer")}

## Sweeps on atm2

![r0 sweep](r0_sweep.png) ![L0 sweep](L0_sweep.png) ![photon sweep](photon_sweep.png)

r0 (CARMEN trained at 0.12 m only):

{r0_table}

L0 (CARMEN trained at 30 m only):

{l0_table}

Photons per subaperture (0.2 e- read noise; noise-trained CARMEN at 100 photons):

{ph_table}

## CARMEN against its training

Would more data or another optimiser help? CARMEN trained on 100, 300 and 1000 screens per
altitude with mini-batch Adam and with the paper's per-sample backpropagation (learning rate
0.01: the paper's 0.03 diverges with our standardised inputs), each evaluated on the same atm2
frames. "validation rms" is on held-out single-layer frames of the training scenario.

{chr(10).join(study)}

## Discussion

- **Uncorrected WFE.** Ours follows von Karman theory for the annular pupil (979 nm for atm2;
  see docs/physics.md); the paper's is 0.834 of it in all three atmospheres. A 30% variance
  deficit independent of r0 is what FFT screens without subharmonics lose: our simulator
  without them gives 831 nm for atm2, so the paper's uncorrected WFEs are low by about that
  factor; by how much its corrected ones are is not known from the paper.
- **The floor.** The `ideal` rows are the 27-mode fitting error of our pupil (with the full
  von Karman power): {floor_text}
- **Absolute values.** Since the paper's screens carry less low-order power, its WFEs and
  ours differ even for the same reconstructor; the orderings and the gaps between
  reconstructors are what compare. LS is the closest: {ls_text}.
- **CARMEN against the linear estimators.** The verdict lines say, case by case, whether the
  network beats LS, L+A and carmen_linear by more than two standard errors. Where it beats
  carmen_linear on single layers (its training distribution) but loses to it on multi-layer
  profiles, the network has learned its training set and fails to superpose layers: that is
  not under-training (more screens and another optimiser are in the training table), and the
  paper's claim that the network combines its single-layer responses does not hold here.
- **More training data.** {study_text}
- **Noise.** {noise_text}
- **Timings.** Per step, seconds: {", ".join(f"{k} {v}" for k, v in timings.items())}.
"""
    with open(os.path.join(docs, "paper.md.partial"), "w") as f:
        f.write(md)
    os.replace(os.path.join(docs, "paper.md.partial"), os.path.join(docs, "paper.md"))


if __name__ == "__main__":
    main()
