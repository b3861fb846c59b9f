#!/usr/bin/python3
"""Writes docs/results/carmen_study.md from the outputs of scripts/carmen_study.sh (issue 15's
design study): the framing and its derivations, then what every stage measured, each figure
with its paired error and the command that gave it.
Usage: scripts/carmen_study.py report [--smoke] RUN_DIR DOCS_DIR
                                                         write DOCS_DIR/carmen_study.md (--smoke:
                                                         marked as a smoke run)
       scripts/carmen_study.py best RUN_DIR              print the network the hardware stage
                                                         takes and its evaluation stage
"""
import functools
import json
import os
import re
import sys

PRIORS = [("single", "the paper's single layer at 155 altitudes (configs/training/carmen_paper.yaml, "
           "300 frames a case: carmen_linear's set)"),
          ("ground_moving", "ground plus one layer anywhere in 0.5-15.5 km "
           "(configs/training/prior_ground_moving.yaml, 300 profiles x 200 frames)"),
          ("multi", "2-7 random layers, random r0 and L0 (configs/training/prior_multi.yaml, "
           "300 profiles x 200 frames)")]

FRAMING = """## The framing: what a network can win, and where

**One known profile: the optimal estimator is linear.** A Shack-Hartmann WFS with geometric
slopes measures, per subaperture and guide star, the mean gradient of the sum of the layers'
phases along that star's direction; our simulator takes it from the bilinearly interpolated
screens. Both operations are linear, so the slopes are `s = G phi` for the stacked layer phases
`phi`, and the on-axis Zernike coefficients are `z = Z phi` (projections of the summed on-axis
phase). Each layer is a zero-mean Gaussian random field (von Karman statistics; our screens are
filtered Gaussian noise), independent of the others, so `(z, s)` is jointly Gaussian with
`C_ss = G S(p) G^T` and `C_zs = Z S(p) G^T`, where `S(p)` is the phase covariance of profile
`p`. For jointly Gaussian vectors the conditional mean is

    E[z | s] = C_zs C_ss^-1 s,

linear in `s`, and the conditional mean minimises `E[(z - f(s))^T Q (z - f(s))]` over *all*
functions `f` for every positive definite `Q`, in particular the pupil's Zernike Gram matrix
that turns mode errors into residual WFE (carmen/host/montecarlo.h; the fitting error does not
depend on the estimator). L+A learned on the profile itself, `W = C^_zs (C^_ss + lambda I)^-1`
from N frames (golden_model/recon/linear.h), converges to it: its excess error falls as
`n_slopes / N` (216 slopes; the table below gives `la_<N> - la`, L+A on fewer of the profile's
frames against `la`). So on one known profile no network can beat L+A except by L+A's
finite-sample error.

**An unknown profile drawn from a prior: the optimum is no longer linear.** If the profile `p` is
drawn from a prior `pi`, then given `p` the slopes are `N(0, C_ss(p))` and

    E[z | s] = sum_p w_p(s) C_zs(p) C_ss(p)^-1 s,
    w_p(s) = pi(p) N(s; 0, C_ss(p)) / sum_q pi(q) N(s; 0, C_ss(q)),

a mixture whose weights depend on `s` through `s^T C_ss(p)^-1 s` and `det C_ss(p)`: non-linear.
The best *linear* estimator on the prior is `W_pi = E_pi[C_zs] (E_pi[C_ss])^-1`, which
`linear_prior_<prior>` learns on the prior's frames (and `carmen_linear` on CARMEN's own
single-layer set). On a test profile `p`, L+A learned on `p` is optimal among all estimators, so
the most any network trained on that prior can win over the prior's linear MMSE is

    gap 1 (p, prior) = WFE(linear_prior_<prior>) - WFE(la on p),

measured below on the same test frames with paired errors. A network that reaches `la` on `p`
has closed the gap; none can go below it (beyond `la`'s finite-sample error).

**A corollary, and a check of the framing.** If a prior varied only r0 (the Cn2 fractions and L0
fixed), every covariance would scale by the same `(r0 / r0_ref)^(-5/3)`, `W(p)` would be the same
matrix for every `p`, and the mixture's conditional mean would be that one linear map: no room
for a network at all without noise. Noise breaks this (`C_nn` does not scale with r0), and so do
L0 (it changes the spectrum's shape) and the altitudes and fractions of the layers, which is what
the multi-layer priors vary.

**Non-linear measurement opens more room.** With photon and read noise, a thresholded centre of
gravity and the diffractive WFS's spot truncation, `s` is no longer `G phi`, `(z, s)` is no longer
jointly Gaussian and even for one known profile `E[z | s]` need not be linear. Gap 2 below
measures what that costs the best linear estimator, on the same truth frames.
"""

PROFILES = ["atm1", "atm2", "atm3", "seven_layer"]
DISPLACEMENTS = [250, 500, 1000, 2000]  # m, configs/eval/study_stale.yaml


@functools.lru_cache(maxsize=None)
def read_json(*parts):
    """A JSON file of the run, read once however many sections use it (never modified)."""
    with open(os.path.join(*parts)) as f:
        return json.load(f)


def load(run, name):
    """An evaluation's results.json (carmen evaluate)."""
    return read_json(run, name, "results.json")


def pm(v, e, prec=1):
    return f"{v:.{prec}f} +- {e:.{prec}f}"


def la_frames(res):
    """L+A's learning frames and those of its convergence entry la_<N> (the first case's)."""
    c = res["cases"][0]
    n = next(int(e[3:]) for e in c["reconstructors"] if re.fullmatch(r"la_[0-9]+", e))
    return c["la"]["learn_frames"], n


def gap1_table(res):
    """Per case: la's WFE, then every entry's paired difference from la."""
    entries = [f"la_{la_frames(res)[1]}", "ls"] + [f"linear_prior_{p}" for p, _ in PRIORS]
    rows = ["| case | ideal | la (nm) | " + " | ".join(f"{e} - la" for e in entries) + " |",
            "| --- | --- | --- |" + " --- |" * len(entries)]
    for c in res["cases"]:
        r, p = c["reconstructors"], c["paired"]["la"]
        cells = [pm(p[e]["wfe_delta_nm"], p[e]["wfe_delta_err_nm"]) for e in entries]
        rows.append(f"| {c['name']} | {r['ideal']['wfe_nm']:.0f} | "
                    f"{pm(r['la']['wfe_nm'], r['la']['wfe_err_nm'])} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def gap1_reading(res):
    """The sentences the numbers support, computed from them."""
    def delta(c, e):
        return c["paired"]["la"][e]["wfe_delta_nm"]

    inside = [c for c in res["cases"] if c["name"] in PROFILES]
    outside = [c for c in res["cases"] if c["name"].startswith("outside.")]
    out = []
    for prior, _ in PRIORS:
        g = [delta(c, f"linear_prior_{prior}") for c in inside]
        h = [delta(c, f"linear_prior_{prior}") for c in outside]
        out.append(f"- `linear_prior_{prior}`: gap 1 is {min(g):.1f} to {max(g):.1f} nm on atm1-3 and "
                   f"seven_layer, {min(h):.0f} to {max(h):.0f} nm on the {len(outside)} outside "
                   f"profiles.")
    learn, n = la_frames(res)
    # excess(N) = k / N, so excess(learn) = (la_n - la) n / (learn - n)
    own = [delta(c, f"la_{n}") * n / (learn - n) for c in res["cases"]]
    out.append(f"- `la` itself is not quite the optimum: its excess error falls as 1/N, so with "
               f"{learn:,} frames it is {n / (learn - n):.2f} times `la_{n} - la`: {min(own):.1f} "
               f"to {max(own):.1f} nm here.")
    single = [delta(c, "linear_prior_single") for c in inside]
    multi = [delta(c, "linear_prior_multi") for c in inside]
    if max(multi) < min(single) / 3:
        out.append(f"- On atm1-3 and seven_layer the single-layer prior's gap ({min(single):.0f}-"
                   f"{max(single):.0f} nm) is over three times the multi-layer prior's "
                   f"({min(multi):.0f}-{max(multi):.0f} nm): a linear estimator learned on random "
                   f"multi-layer profiles comes within {max(multi):.0f} nm of L+A on the true "
                   f"profile. Most of the single-layer estimators' deficit (carmen_linear's, and "
                   f"CARMEN's in docs/results/paper.md) is their training prior's, not a matter of "
                   f"linearity.")
    else:
        out.append(f"- On atm1-3 and seven_layer the single-layer prior's gap is {min(single):.0f}-"
                   f"{max(single):.0f} nm, the multi-layer prior's {min(multi):.0f}-"
                   f"{max(multi):.0f} nm.")
    out.append("- In this noiseless geometric regime a network trained on a prior can win at most "
               "gap 1 over that prior's linear MMSE (on each profile, L+A on it is optimal).")
    others = ["ls"] + [f"linear_prior_{p}" for p, _ in PRIORS]
    nearest = min((delta(c, e), e) for c in outside for e in others)
    out.append(f"- Outside every prior (configs/sim/study_outside.yaml) every estimator learned "
               f"elsewhere, LS included, is at least {nearest[0]:.0f} nm behind L+A learned on the "
               f"profile (the nearest: `{nearest[1]}`). Gap 1 there measures the priors' mismatch: "
               f"room only for an estimator whose prior covers such profiles.")
    return "\n".join(out)


def across(res):
    return {p["name"]: p for p in res["paired_across"]}


def outside_draws(res):
    """The out-of-prior profiles as evaluated (results.json's resolved atmosphere)."""
    rows = ["| profile | r0 (m) | L0 (m) | layers: altitude (km) x Cn2 fraction |",
            "| --- | --- | --- | --- |"]
    for c in res["cases"]:
        if not c["name"].startswith("outside."):
            continue
        a = c["atmosphere"]
        layers = ", ".join(f"{l['altitude_m'] / 1000:.1f} x {l['fraction']:.2f}" for l in a["layers"])
        rows.append(f"| {c['name']} | {a['r0_m']:.3f} | {a['L0_m']:g} | {layers} |")
    return "\n".join(rows)


def gap2_table(res):
    """Per profile: la on geometric slopes, then what the diffractive WFS and noise add."""
    pairs = across(res)
    levels = sorted({int(n.rsplit("_", 1)[1][:-2]) for n in pairs if n.startswith("noise_")})
    wfe = {c["name"]: c["reconstructors"]["la"] for c in res["cases"]}
    rows = ["| profile | la, geometric (nm) | diffractive - geometric | "
            + " | ".join(f"{n} ph - noiseless" for n in levels) + " |",
            "| --- | --- | --- |" + " --- |" * len(levels)]
    for p in PROFILES:
        d = pairs[f"diffraction_{p}"]
        cells = []
        for n in levels:
            q = pairs.get(f"noise_{p}_{n}ph")
            cells.append(pm(q["wfe_delta_nm"], q["wfe_delta_err_nm"]) if q else "-")
        rows.append(f"| {p} | {pm(wfe[p]['wfe_nm'], wfe[p]['wfe_err_nm'])} | "
                    f"{pm(d['wfe_delta_nm'], d['wfe_delta_err_nm'])} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def gap2_reading(res, gap1):
    pairs = across(res)
    diff = [pairs[f"diffraction_{p}"]["wfe_delta_nm"] for p in PROFILES]
    n100 = [pairs[f"noise_{p}_100ph"]["wfe_delta_nm"] for p in PROFILES]
    n10 = [pairs[f"noise_{p}_10ph"]["wfe_delta_nm"] for p in PROFILES]
    n1000 = [pairs[f"noise_{p}_1000ph"]["wfe_delta_nm"] for p in PROFILES]
    return "\n".join([
        f"- The diffractive WFS without noise costs L+A {min(diff):.1f} to {max(diff):.1f} nm "
        f"over geometric slopes; 100 photons a subaperture (the paper's) {min(n100):.1f} to "
        f"{max(n100):.1f} nm more; 10 photons {min(n10):.0f} to {max(n10):.0f} nm more; 1000 "
        f"photons {min(n1000):.1f} to {max(n1000):.1f} nm.",
        "- This is the cost of non-linear, noisy measurement to the best *linear* estimator of "
        "that measurement (L+A learned on it). It is the room a network could win only in part: "
        "the information that noise destroys is gone for every estimator, and gap 2 does not say "
        "how much of it a non-linear map of the same slopes could recover."] + room(pairs, gap1))


def room(pairs, gap1):
    """Where gap 2 (atm2's photon sweep) exceeds gap 1 (the multi-layer prior's on atm2)."""
    levels = sorted(int(n.rsplit("_", 1)[1][:-2]) for n in pairs if n.startswith("noise_atm2_"))
    cost = {n: pairs[f"noise_atm2_{n}ph"]["wfe_delta_nm"] for n in levels}
    g1 = next(c for c in gap1["cases"] if c["name"] == "atm2")["paired"]["la"]["linear_prior_multi"]
    above = [n for n in levels if cost[n] > g1["wfe_delta_nm"]]
    if not above:
        return [f"- On atm2 the noise costs less than gap 1 ({g1['wfe_delta_nm']:.1f} nm) at every "
                f"photon level measured."]
    return [f"- On atm2 the noise costs more than gap 1 of the multi-layer prior "
            f"({g1['wfe_delta_nm']:.1f} nm) at {', '.join(str(n) for n in above)} photons a "
            f"subaperture ({', '.join(f'{cost[n]:.0f}' for n in above)} nm): the regime where a "
            f"network has more room than on geometric slopes."]


def stale_table(res):
    """Per displacement of the 8 km layer: fresh L+A, what stale L+A loses, and the priors'
    linear MMSE against stale L+A."""
    pairs = across(res)
    cases = {c["name"]: c for c in res["cases"]}
    rows = ["| layer moved by | la fresh (nm) | la stale - la fresh | "
            "linear_prior_ground_moving - la stale | linear_prior_multi - la stale |",
            "| --- | --- | --- | --- | --- |"]
    for d in [0] + DISPLACEMENTS:
        fresh = cases["two_layer" if d == 0 else f"moved_{d}"]["reconstructors"]["la"]
        st = pairs[f"stale_{d}m"]
        lp = cases[f"moved_{d}_stale"]["paired"]["la"]
        cells = [pm(lp[f"linear_prior_{p}"]["wfe_delta_nm"], lp[f"linear_prior_{p}"]["wfe_delta_err_nm"])
                 for p in ["ground_moving", "multi"]]
        rows.append(f"| {d} m | {pm(fresh['wfe_nm'], fresh['wfe_err_nm'])} | "
                    f"{pm(st['wfe_delta_nm'], st['wfe_delta_err_nm'])} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def stale_reading(res, gaps):
    pairs = across(res)
    cases = {c["name"]: c for c in res["cases"]}
    inside = [c["paired"]["la"][f"linear_prior_{p}"]["wfe_delta_nm"]
              for c in gaps["cases"] if c["name"] in PROFILES for p in ["ground_moving", "multi"]]
    base = cases["two_layer"]["paired"]["la"]

    def significant(p):
        return abs(p["wfe_delta_nm"]) > 2 * p["wfe_delta_err_nm"]

    out = [f"- Control: L+A calibrated on the same profile with other draws differs from fresh L+A "
           f"by {pm(pairs['stale_0m']['wfe_delta_nm'], pairs['stale_0m']['wfe_delta_err_nm'], 2)} nm."]
    r0, L0 = pairs["stale_r0"], pairs["stale_L0"]
    r0_case = cases["atm2_r0_0.08"]["atmosphere"]["r0_m"]
    L0_case = cases["atm2_L0_10"]["atmosphere"]["L0_m"]
    out.append(f"- The framing's corollary {'fails' if significant(r0) else 'holds'}: r0 changed to "
               f"{r0_case:g} m since L+A's calibration on atm2 costs "
               f"{pm(r0['wfe_delta_nm'], r0['wfe_delta_err_nm'], 2)} nm. L0 changed to {L0_case:g} m "
               f"costs {pm(L0['wfe_delta_nm'], L0['wfe_delta_err_nm'], 2)} nm"
               + (" (its spectrum's shape changed)." if significant(L0) else " (nothing measurable)."))
    gm, mu = base["linear_prior_ground_moving"]["wfe_delta_nm"], base["linear_prior_multi"]["wfe_delta_nm"]
    out.append(f"- On this two-layer profile the priors' linear MMSE is {gm:.1f} nm (ground_moving) and "
               f"{mu:.1f} nm (multi) from fresh L+A, against {min(inside):.0f}-{max(inside):.0f} nm on "
               f"atm1-3 and seven_layer"
               + (": a strong high layer is where a linear map averaged over a prior loses most, "
                  "and so where a network trained on that prior has the most room."
                  if min(gm, mu) > max(inside) else "."))
    for prior in ["ground_moving", "multi"]:
        wins = [d for d in DISPLACEMENTS
                if cases[f"moved_{d}_stale"]["paired"]["la"][f"linear_prior_{prior}"]["wfe_delta_nm"]
                < -2 * cases[f"moved_{d}_stale"]["paired"]["la"][f"linear_prior_{prior}"]["wfe_delta_err_nm"]]
        out.append(f"- `linear_prior_{prior}` beats stale L+A by more than two standard errors "
                   + (f"once the layer has moved by {', '.join(f'{d} m' for d in wins)}." if wins
                      else "at no displacement measured."))
    return "\n".join(out)


NETS = [("single_w216", "single"), ("ground_moving_w216", "ground_moving"), ("multi_w216", "multi"),
        ("multi_w216_seed2", "multi"), ("multi_w216_seed3", "multi"), ("multi_w432", "multi"),
        ("multi_ens3", "multi")]


def noise_nets(res):
    """The low-light networks of nets_noise_eval: (name, prior, photons), a w216 network and its
    seeds' ensemble per photon level of the evaluation's cases."""
    levels = sorted({photons(c) for c in res["cases"]})
    return [(f"multi_{n}ph_{k}", f"multi_{n}ph", n) for n in levels for k in ["w216", "ens3"]]


def all_nets(run):
    """Every network the study evaluates: (name, prior), the noiseless ones, then low light."""
    return NETS + [(n, p) for n, p, _ in noise_nets(load(run, "nets_noise_eval"))]


def net_record(run, name):
    """A network's weights file (carmen train): its architecture and training record."""
    return read_json(run, "nets", name + ".json")


def nets_training(run):
    rows = ["| network | prior | hidden | seed | epochs (best) | validation rms error per mode (nm) |",
            "| --- | --- | --- | --- | --- | --- |"]
    for name, prior in all_nets(run):
        net = net_record(run, name)
        t, hidden = net["training"], net["architecture"]["hidden"]
        if "ensemble" in t:
            members = ", ".join(os.path.basename(m["file"])[:-5] for m in t["ensemble"]["members"])
            rows.append(f"| {name} | {prior} | {hidden} | ensemble of {members} | - | - |")
            continue
        rows.append(f"| {name} | {prior} | {hidden} | {t['seed']} | {t['epochs_run']} "
                    f"({t['best_epoch']}) | {t['best_validation_rmse_nm']:.2f} |")
    return "\n".join(rows)


def nets_table(res, against):
    """Per case: every network's WFE minus `against(prior)` on the same frames."""
    rows = ["| case | la (nm) | " + " | ".join(n for n, _ in NETS) + " |",
            "| --- | --- |" + " --- |" * len(NETS)]
    for c in res["cases"]:
        la = c["reconstructors"]["la"]
        cells = []
        for name, prior in NETS:
            d = c["paired"][against(prior)][f"net_{name}"]
            cells.append(pm(d["wfe_delta_nm"], d["wfe_delta_err_nm"]))
        rows.append(f"| {c['name']} | {pm(la['wfe_nm'], la['wfe_err_nm'])} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def nets_reading(res):
    def d(c, ref, e):
        return c["paired"][ref][e]["wfe_delta_nm"], c["paired"][ref][e]["wfe_delta_err_nm"]

    out = []
    for name, prior in NETS:
        wins = [c["name"] for c in res["cases"]
                if d(c, f"linear_prior_{prior}", f"net_{name}")[0]
                < -2 * d(c, f"linear_prior_{prior}", f"net_{name}")[1]]
        inside = [c["name"] for c in res["cases"] if not c["name"].startswith("outside.")]
        won_inside = [w for w in wins if w in inside]
        out.append(f"- `{name}` beats its own prior's linear MMSE by more than two standard errors on "
                   f"{len(won_inside)} of the {len(inside)} profiles inside or near the priors"
                   + (f" ({', '.join(won_inside)})" if won_inside else "")
                   + f", and on {len(wins) - len(won_inside)} of the "
                   f"{len(res['cases']) - len(inside)} outside profiles.")
    seeds = [n for n, _ in NETS if n.startswith("multi_w216")]

    def by_seed(c):
        return [d(c, "linear_prior_multi", f"net_{n}")[0] for n in seeds]

    near = [c for c in res["cases"] if not c["name"].startswith("outside.")]
    far = [c for c in res["cases"] if c["name"].startswith("outside.")]
    spread_near = [max(by_seed(c)) - min(by_seed(c)) for c in near]
    spread_far = [max(by_seed(c)) - min(by_seed(c)) for c in far]
    paired_err = max(c["paired"]["linear_prior_multi"][f"net_{n}"]["wfe_delta_err_nm"]
                     for c in res["cases"] for n in seeds)
    within = all(min(by_seed(c)) <= d(c, "linear_prior_multi", "net_multi_w432")[0] <= max(by_seed(c))
                 for c in res["cases"])
    out.append(f"- The training seed moves a network's result by {min(spread_near):.1f} to "
               f"{max(spread_near):.1f} nm on the profiles inside or near the priors and "
               f"{min(spread_far):.1f} to {max(spread_far):.1f} nm outside (the three seeds of "
               f"`multi_w216`), against paired Monte-Carlo errors of at most {paired_err:.1f} nm"
               + (": a network's figure is known to about the seed spread, and a win smaller than "
                  "it is no win." if min(spread_near) > paired_err else ".")
               + " Twice the width "
               f"(`multi_w432`) " + ("stays within the seeds' spread on every profile."
                                     if within else "leaves the seeds' spread on some profiles."))
    ens = [d(c, "linear_prior_multi", "net_multi_ens3")[0] - min(by_seed(c)) for c in res["cases"]]
    below = sum(e < 0 for e in ens)
    out.append(f"- The three seeds' ensemble (`multi_ens3`, `carmen ensemble`) minus the best of "
               f"its members on each profile is {min(ens):+.1f} to {max(ens):+.1f} nm: it is below "
               f"all three on {below} of the {len(ens)} profiles (point values; each carries about "
               f"the paired errors above).")
    stale = next(c for c in res["cases"] if c["name"] == "moved_1000_stale")
    best = min(NETS, key=lambda n: d(stale, "la", f"net_{n[0]}")[0])[0]
    v, e = d(stale, "la", f"net_{best}")
    out.append(f"- Against L+A calibrated before the layer moved by 1000 m (`moved_1000_stale`), the "
               f"best network, `{best}`, is {pm(v, e)} nm from stale L+A"
               + (" (it wins)." if v < -2 * e else " (it does not win)."))
    return "\n".join(out)


def hardware(run):
    """Per width: the data path's cost from `carmen hwmodel --json`."""
    rows = ["| hidden | MACs a frame | cycles a frame (4 lanes) | frames/s at the clock | "
            "fits the UP5K? | devices it fits |", "| --- | --- | --- | --- | --- | --- |"]
    clock = None
    widths = [n for n in os.listdir(os.path.join(run, "hw")) if re.fullmatch(r"w[0-9]+\.json", n)]
    for name in sorted(widths, key=lambda n: int(n[1:-5])):
        with open(os.path.join(run, "hw", name)) as f:
            h = json.load(f)
        clock = h["system"]["clock_mhz"]
        up5k = next(d for d in h["devices"] if d["name"] == "up5k")
        fits = [d["name"] for d in h["devices"] if d["fits"]]
        rows.append(f"| {h['system']['hidden']} | {h['macs_per_frame']:,} | "
                    f"{h['cycles']['interval_cycles']:,} | {h['frames_per_second']:.0f} | "
                    + ("yes" if up5k["fits"] else "no: " + ", ".join(up5k["over"])) + " | "
                    + (", ".join(fits) if fits else "none") + " |")
    return clock, "\n".join(rows)


def photons(case):
    """A low-light case's photons a subaperture, from its name (configs/eval/study_nets_noise.yaml:
    <profile>_<n>ph)."""
    return int(case["name"].rsplit("_", 1)[1][:-2])


def noise_table(res):
    """Per case: what each estimator loses to L+A learned on the case's own noisy frames, the
    network of the case's photon level also against its prior's linear MMSE."""
    rows = ["| case | la (nm) | linear_prior_multi - la | net_multi_w216 - la | "
            "linear_prior_multi_<n>ph - la | net_multi_<n>ph_w216 - la | "
            "net_multi_<n>ph_w216 - linear_prior_multi_<n>ph | "
            "net_multi_<n>ph_ens3 - linear_prior_multi_<n>ph |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for c in res["cases"]:
        n, la, p = photons(c), c["reconstructors"]["la"], c["paired"]
        cells = [p["la"][e] for e in ["linear_prior_multi", "net_multi_w216",
                                      f"linear_prior_multi_{n}ph", f"net_multi_{n}ph_w216"]]
        cells += [p[f"linear_prior_multi_{n}ph"][f"net_multi_{n}ph_{k}"] for k in ["w216", "ens3"]]
        rows.append(f"| {c['name']} | {pm(la['wfe_nm'], la['wfe_err_nm'])} | "
                    + " | ".join(pm(d["wfe_delta_nm"], d["wfe_delta_err_nm"]) for d in cells) + " |")
    return "\n".join(rows)


def noise_reading(res):
    out = []
    for n in sorted({photons(c) for c in res["cases"]}):
        cases = [c for c in res["cases"] if photons(c) == n]
        prior = f"multi_{n}ph"
        lin = [c["paired"]["la"][f"linear_prior_{prior}"]["wfe_delta_nm"] for c in cases]
        mism = [c["paired"]["la"]["linear_prior_multi"]["wfe_delta_nm"] for c in cases]
        out.append(f"- At {n} photons, each estimator's WFE minus L+A's (learned on the true "
                   f"profile's own noisy frames): the prior's linear MMSE (`linear_prior_{prior}`) "
                   f"{min(lin):+.1f} to {max(lin):+.1f} nm, the noiseless prior's "
                   f"(`linear_prior_multi`) {min(mism):+.0f} to {max(mism):+.0f} nm.")
        if min(mism) > 0 and min(lin) >= 0:
            kept = [100 * (1 - a / b) for a, b in zip(lin, mism)]
            out.append(f"  Learning on the noisy frames recovers {min(kept):.0f}-{max(kept):.0f}% "
                       f"of what the noiseless prior's estimator loses to L+A; at most "
                       f"{max(lin):.1f} nm is left between the noisy prior's linear MMSE and L+A.")
        for name, _, k in noise_nets(res):
            if k != n:
                continue
            own = [c["paired"][f"linear_prior_{prior}"][f"net_{name}"] for c in cases]
            vs_la = [c["paired"]["la"][f"net_{name}"] for c in cases]
            wins = sum(d["wfe_delta_nm"] < -2 * d["wfe_delta_err_nm"] for d in own)
            beats_la = sum(d["wfe_delta_nm"] < -2 * d["wfe_delta_err_nm"] for d in vs_la)
            v = [d["wfe_delta_nm"] for d in own]
            out.append(f"  `{name}` minus the prior's linear MMSE is {min(v):+.1f} to {max(v):+.1f} "
                       f"nm: it beats it by more than two standard errors on {wins} of "
                       f"{len(cases)} profiles, and L+A on {beats_la}.")
    return "\n".join(out)


def rom_images(run):
    """The quantised network (carmen quantize): its formats and ROM images."""
    m = read_json(run, "hw", "net_l4", "manifest.json")
    f, sched = m["formats"], m["schedule"]
    bits = sum(i["depth"] * i["width"] for i in m["images"])
    rows = ["| image | tensor | depth (words) | width (bits) | format |", "| --- | --- | --- | --- | --- |"]
    rows += [f"| {i['name']} | {i['tensor']} | {i['depth']:,} | {i['width']} | `{i['format']}` |"
             for i in m["images"]]
    kinds = " ".join(f".{k}" for k in sorted(m["images"][0]["files"]))
    head = (f"{len(m['images'])} images on {m['lanes']} lanes, {bits:,} bits in all, each as "
            f"`{kinds}`, with hls/'s "
            f"`carmen_net.h` and the RTL's `carmen_core.vc`. Formats: input `{f['input']}`, w1 "
            f"`{f['w1']}`, act_in `{f['act_in']}`, act_out `{f['act_out']}`, w2 `{f['w2']}`, output "
            f"`{f['output']}`; the sigmoid a {m['sigmoid']['method']} of {m['sigmoid']['size']} "
            f"entries (max error {m['sigmoid']['max_error']:.4f}); the schedule "
            f"{sched['interval_cycles']:,} cycles a frame, {sched['latency_cycles']:,} latency.")
    return head + "\n\n" + "\n".join(rows)


def precision_point(label, c):
    """One row of the precision table: a qstudy point (its passes, or why it cannot be built)."""
    if "infeasible" in c:
        return f"| {label} | infeasible: {c['infeasible']} | - | - |"
    passes = c["passes"] if isinstance(c["passes"], bool) else all(c["passes"].values())
    return (f"| {label} | {'yes' if passes else 'no'} | {c['worst_increase_upper_nm']:.2f} | "
            f"{100 * c['worst_increase_upper_relative']:.2f}% |")


def precision_study(run):
    """carmen qstudy on the default study: the shipped formats measured, and the smallest passing
    formats it finds for this network."""
    q = read_json(run, "hw", "qstudy", "quantisation.json")
    rows = ["| formats | passes | worst WFE increase, upper bound (nm) | relative |",
            "| --- | --- | --- | --- |"]
    for c in q["candidates"]:  # a label is a precision file, relative to the study's config
        path = os.path.normpath(os.path.join(os.path.dirname(q["config"]), c["label"]))
        rows.append(precision_point(os.path.relpath(path) if os.path.isabs(path) else path, c))
    for c in q["choices"].values():
        label = f"smallest passing ({c['criterion']})"
        if "formats" in c:
            f = c["formats"]
            label += (f": input `{f['input']}`, w1 `{f['w1']}`, act_in `{f['act_in']}`, act_out "
                      f"`{f['act_out']}`, w2 `{f['w2']}`, output `{f['output']}`, sigmoid "
                      f"{c['sigmoid']['method']} {c['sigmoid']['size']}")
        rows.append(precision_point(label, c))
    floats = ", ".join(f"{k} {v['wfe_nm']:.0f} nm" for k, v in q["float"].items())
    return (f"{q['frames_per_case']:,} frames a case ({floats} in float), thresholds "
            f"{q['thresholds']['absolute_nm']} nm and {100 * q['thresholds']['relative']:.0f}%:\n\n"
            + "\n".join(rows))


def cosim(run):
    c = read_json(run, "hw", "cosim.json")
    backends = sorted(c["mismatches"])
    out = [f"`carmen cosim`: {c['frames']:,} frames ({c['source']}) through "
           f"{', '.join(backends)}, every Zernike compared with the integer reference: "
           + "; ".join(f"{b} {c['mismatches'][b]} mismatches (max {c['max_abs_lsb'][b]} LSB)"
                       for b in backends) + "."]
    if "rtl_cycles_per_frame" in c:
        ii = c["rtl_ii_cycles"]
        out.append(f"The RTL took {c['rtl_cycles_per_frame']:,} cycles a frame (the cycle model "
                   f"{c['model_cycles_per_frame']:,}) and an interval of "
                   + (f"{ii:,}" if ii is not None else "(not measured)")
                   + f" (the model {c['model_ii_cycles']:,}).")
    else:
        out.append("The RTL was not among the backends.")
    out.append("The co-simulation " + ("passed." if c["passed"] else "FAILED."))
    return " ".join(out)


def hardware_eval(run):
    """The best network's hardware entries against the float network on the same frames."""
    res = read_json(run, "hw", "eval", "results.json")
    names = sorted(res["cases"][0]["hardware"])
    bits = [n for n in names if "frames_differing_from_carmen_fixed" in res["cases"][0]["hardware"][n]]
    rows = ["| case | float network (nm) | " + " | ".join(f"{n} - float" for n in names)
            + "".join(f" | {n}: frames differing from carmen_fixed" for n in bits) + " |",
            "| --- | --- |" + " --- |" * (len(names) + len(bits))]
    for c in res["cases"]:
        h, f = c["hardware"], c["reconstructors"]["carmen"]
        rows.append(f"| {c['name']} | {pm(f['wfe_nm'], f['wfe_err_nm'])} | "
                    + " | ".join(pm(h[n]["wfe_delta_nm"], h[n]["wfe_delta_err_nm"], 2) for n in names)
                    + "".join(f" | {h[n]['frames_differing_from_carmen_fixed']}" for n in bits)
                    + " |")
    return res["cases"][0]["frames"], names, "\n".join(rows)


def proposed(run):
    """The structures the data path cannot run yet: `carmen hwmodel --hidden2 / --skip`."""
    rows = ["| structure | MACs a frame | cycles a frame (proposed, 4 lanes) | frames/s | "
            "weight words a lane (of an SPRAM's) | hardware work |",
            "| --- | --- | --- | --- | --- | --- |"]
    for name in sorted(n for n in os.listdir(os.path.join(run, "hw")) if n.startswith("proposed_")):
        p = read_json(run, "hw", name)["proposed"]
        rows.append(f"| {p['layers']} | {p['macs_per_frame']:,} | {p['cycles']:,} | "
                    f"{p['frames_per_second']:.0f} | {p['weight_words_per_lane']:,} of "
                    f"{p['spram_words']:,} ({'fits' if p['fits_spram_a_lane'] else 'over'}) | "
                    + "; ".join(p["hardware_work"]) + " |")
    return "\n".join(rows)


def minmax(values):
    v = list(values)
    return min(v), max(v)


def seed_spread(case, prior):
    """The training seed's spread on a case: the range of `prior`'s three w216 seeds against
    its linear MMSE (nm)."""
    v = [case["paired"][f"linear_prior_{prior}"][f"net_{prior}_w216{k}"]["wfe_delta_nm"]
         for k in ["", "_seed2", "_seed3"]]
    return max(v) - min(v)


def regimes(run):
    """Each regime: its name, the evaluation stage its cases come from, its cases, its networks,
    the baseline each is judged against and the prior whose seeds give the seed spread there."""
    nets, noisy = load(run, "nets_eval"), load(run, "nets_noise_eval")
    near = [c for c in nets["cases"] if not c["name"].startswith("outside.")
            and not c["name"].endswith("_stale")]
    far = [c for c in nets["cases"] if c["name"].startswith("outside.")]
    stale = [c for c in nets["cases"] if c["name"].endswith("_stale")]
    yield "noiseless, profiles inside or near the priors", "nets", near, NETS, best_linear, "multi"
    yield "noiseless, profiles outside every prior", "nets", far, NETS, best_linear, "multi"
    yield ("noiseless, L+A stale (the layer moved 1000 m)", "nets", stale, NETS, lambda c: "la",
           "multi")
    for n in sorted({n for _, _, n in noise_nets(noisy)}):
        yield (f"{n} photons a subaperture", "nets_noise",
               [c for c in noisy["cases"] if photons(c) == n],
               [(m, p) for m, p, k in noise_nets(noisy) if k == n], best_linear, f"multi_{n}ph")


def best_linear(case):
    """The case's best linear estimator learned without its profile: the lowest-WFE
    linear_prior_<prior> among the paired references."""
    refs = [r for r in case["paired"] if r.startswith("linear_prior_")]
    return min(refs, key=lambda r: case["reconstructors"][r]["wfe_nm"])


def mean_vs_la(name, cases):
    return sum(c["paired"]["la"][f"net_{name}"]["wfe_delta_nm"] for c in cases) / len(cases)


def judged(run):
    """Per regime, its best network (the lowest mean WFE against L+A on the regime's cases, the
    one reference every network of the regime shares) and how it fares against its baseline: a
    case is won when the difference is below minus two paired standard errors and minus the
    training seed's spread on that case."""
    for title, stage, cases, nets, base, spread in regimes(run):
        name, _ = min(nets, key=lambda n: mean_vs_la(n[0], cases))
        ds = [(c["paired"][base(c)][f"net_{name}"], seed_spread(c, spread)) for c in cases]
        wins = sum(d["wfe_delta_nm"] < -2 * d["wfe_delta_err_nm"] - sp for d, sp in ds)
        yield {"title": title, "stage": stage, "cases": cases, "name": name,
               "baseline": ", ".join(sorted({base(c) for c in cases})),
               "deltas": [d["wfe_delta_nm"] for d, _ in ds], "wins": wins}


def best(run):
    """The network the hardware stage takes: the best network of the regime where the best
    networks win the most cases; when none wins anywhere, the first regime's (noiseless, inside
    or near the priors: the paper's question)."""
    return max(judged(run), key=lambda r: r["wins"])  # max keeps the first of equals


def verdict(run):
    rows = ["| regime | best network | baseline | its WFE - the baseline's (nm), over the cases | "
            "cases it wins | beats the baseline? | its WFE - fresh L+A's (nm) |",
            "| --- | --- | --- | --- | --- | --- | --- |"]
    said = []
    for r in judged(run):
        n, v, wins = len(r["cases"]), r["deltas"], r["wins"]
        fresh = None if r["baseline"] == "la" else minmax(
            c["paired"]["la"][f"net_{r['name']}"]["wfe_delta_nm"] for c in r["cases"])
        rows.append(f"| {r['title']} | `{r['name']}` | {r['baseline']} | {min(v):+.1f} to "
                    f"{max(v):+.1f} | {wins} of {n} | "
                    + ("yes" if wins == n else "in part" if wins else "no") + " | "
                    + ("-" if fresh is None else "{:+.0f} to {:+.0f}".format(*fresh)) + " |")
        if wins:
            said.append(f"- {r['title']}: `{r['name']}` beats {r['baseline']} on {wins} of {n} "
                        f"cases ({min(v):+.1f} to {max(v):+.1f} nm)"
                        + ("" if fresh is None else
                           f", but stays {fresh[0]:.0f} to {fresh[1]:.0f} nm behind L+A learned on "
                           f"the test profile: it earns a place only where L+A cannot be "
                           f"calibrated on the profile in use" if fresh[0] > 0 else
                           f", and against L+A learned on the test profile it is {fresh[0]:+.0f} to "
                           f"{fresh[1]:+.0f} nm") + ".")
    if not said:
        return ("\n".join(rows) + "\n\nNo network earns its place in any regime measured so far: in "
                "each, the best network is no better than the linear estimator it is judged "
                "against, beyond the error bars and the seed spread.")
    return ("\n".join(rows) + "\n\nA network beats its baseline only here:\n\n" + "\n".join(said)
            + "\n\nIn every other regime no network is better than the linear estimator it is "
            "judged against, beyond the error bars and the seed spread.")


def best_table(run):
    """The chosen regime's networks, ranked as best() ranks them."""
    r = best(run)
    nets = next(n for t, _, _, n, _, _ in regimes(run) if t == r["title"])
    rows = ["| network | hidden | mean WFE - la over the regime's cases (nm) |", "| --- | --- | --- |"]
    for name, _ in sorted(nets, key=lambda n: mean_vs_la(n[0], r["cases"])):
        rows.append(f"| {name} | {net_record(run, name)['architecture']['hidden']} | "
                    f"{mean_vs_la(name, r['cases']):+.1f} |")
    return r, "\n".join(rows)


def commands(run):
    """The driver's log: one line per step, `seconds<TAB>command`."""
    rows = ["| step | wall time (s) | command |", "| --- | --- | --- |"]
    with open(os.path.join(run, "commands.txt")) as f:
        for line in f:
            name, secs, cmd = line.rstrip("\n").split("\t", 2)
            rows.append(f"| {name} | {secs} | `{cmd.rstrip()}` |")
    return "\n".join(rows)


SMOKE = """
**A smoke run (`scripts/carmen_study.sh --smoke`): every stage on a few frames, to check that
the study runs. Its figures mean nothing.**
"""
# What each hardware entry of `carmen evaluate` runs.
BACKENDS = {"carmen_fixed": "the integer reference", "carmen_hls": "hls/'s top in C simulation",
            "carmen_rtl": "the Verilated RTL"}


def head_section(run, gaps, smoke):
    return f"""# When does a neural tomographic reconstructor earn its place? (issue 15, in progress)
{SMOKE if smoke else ""}
Generated by `scripts/carmen_study.sh` (the commands and their wall times are at the end) from
source revision `{gaps['source_revision']}`. Every figure is a WFE in nm rms over the pupil
(piston removed, fitting error included), on the test frames each section names (seed
{gaps['seed']}); a difference between two reconstructors is paired (both on the same frames) and
carries the standard error of that difference.

This report grows with the study: so far it holds the framing, the two gaps and stale L+A,
measured before any network is trained, the paper's structure trained on the new priors
(noiseless and in low light, three seeds and their ensemble), what the networks cost in
hardware, the chosen network through the data path, and the verdict on what has been trained.
Still to come: the hard sigmoid and ReLU, a second hidden layer and a skip path trained (the
latter two are costed below, not trained), and SGD with learning-rate schedules.

## The verdict so far

In each regime, the network with the lowest mean WFE against L+A on the regime's cases, judged
against its baseline: on each case the best of the priors' linear MMSE estimators (learned on
the priors' frames, so knowing no more of the test profile than the networks do; the column
names those that were best somewhere), or, for stale L+A, L+A calibrated before the layer
moved. The last column sets it against L+A learned on the test profile itself (the optimum
there, which needs a calibration on that profile). A case counts as won when the difference is
below minus two paired standard errors and below minus the training seed's spread on that case
too (the range of three seeds of the regime's prior's w216 network: `multi` noiseless,
`multi_<n>ph` in low light).

{verdict(run)}

"""


def before_networks(gaps, noise, stale):
    priors = "\n".join(f"- `{p}`: {d}." for p, d in PRIORS)
    return f"""{FRAMING}
## Gap 1: the linear MMSE on each prior against L+A on the true profile

`configs/eval/study_gaps.yaml`, {gaps['cases'][0]['frames']} test frames per profile, noiseless
geometric slopes. The training priors:
{priors}

`la` is L+A learned on {la_frames(gaps)[0]:,} frames of the test profile itself (the optimum, up
to its finite-sample error, which `la_{la_frames(gaps)[1]} - la` measures); `ls` is least squares with virtual DMs,
searched per profile. The test profiles atm1-3 and the seven-layer profile lie inside the
multi-layer prior's support but are none of its draws; the six `outside.*` profiles are drawn
from outside every prior (configs/sim/study_outside.yaml):

{outside_draws(gaps)}

{gap1_table(gaps)}

{gap1_reading(gaps)}

## Gap 2: what non-linear measurement costs the best linear estimator

`configs/eval/study_noise_gap.yaml`, {noise['cases'][0]['frames']} test frames per case. L+A is
learned per case on {noise['cases'][0]['la']['learn_frames']:,} frames of the case's own measurement (the diffractive WFS: 20x20
pixels a subaperture, thresholded centre of gravity at 10% of the brightest pixel, photon noise
and 0.2 e- read noise), so each entry is the best linear estimator of that measurement. All cases
of one profile share their truth frames, so each difference is paired.

{gap2_table(noise)}

{gap2_reading(noise, gaps)}

## Stale L+A: calibrated on one profile, applied after a layer moved

`configs/eval/study_stale.yaml`, {stale['cases'][0]['frames']} test frames per case, noiseless
geometric slopes: the ground (65%) and a layer at 8 km (35%, configs/sim/study_two_layer.yaml),
the layer moved up after calibration. The simulator draws independent frames (no wind), so a
layer "moves" by changing its altitude.

{stale_table(stale)}

{stale_reading(stale, gaps)}

"""


def networks_section(run, nets, noisy):
    return f"""## The networks on the noiseless priors: the paper's structure

One hidden layer of sigmoids, Adam, early stopping on whole profiles held out (`carmen train
--validation-by case`: 10% of the prior's profiles, which the training never sees), each
prior's dataset simulated once so that the network and `linear_prior_<prior>` learn on the
same frames. `configs/eval/study_nets.yaml`, {nets['cases'][0]['frames']} test frames per case,
noiseless geometric slopes; `moved_1000_stale` is the two-layer profile with its layer moved
from 8 to 9 km since L+A's calibration (its `la` is stale).

{nets_training(run)}

Each network's WFE minus its own prior's linear MMSE (negative: the network wins), paired:

{nets_table(nets, lambda prior: "linear_prior_" + prior)}

Each network's WFE minus L+A's on the same frames:

{nets_table(nets, lambda prior: "la")}

{nets_reading(nets)}

## The networks in low light

The multi-layer prior seen through the diffractive WFS at 10 and 30 photons a subaperture (0.2
e- read noise; configs/training/prior_multi_10ph.yaml and _30ph.yaml, the same profiles as
prior_multi), one network of the paper's structure and one linear MMSE learned on each, on the
same frames. `configs/eval/study_nets_noise.yaml`, {noisy['cases'][0]['frames']} test frames
per case; `la` is L+A learned on {noisy['cases'][0]['la']['learn_frames']:,} frames of the case's own noisy measurement (the best
linear estimator of it on the true profile); the noiseless prior's estimators are there too.

{noise_table(noisy)}

{noise_reading(noisy)}

"""


def hardware_section(run):
    hw_clock, hw_table = hardware(run)
    chosen, ranking = best_table(run)
    manifest = read_json(run, "hw", "net_l4", "manifest.json")
    hw_frames, hw_names, hw_eval = hardware_eval(run)
    w = [str(h) for h in sorted({net_record(run, n)["architecture"]["hidden"]
                                 for n, _ in all_nets(run)})]
    widths = ", ".join(w[:-1]) + " or " + w[-1] if len(w) > 1 else w[0]
    return f"""## What the networks cost in hardware

`carmen hwmodel --hidden H --json` (the cycle model of carmen_hls/latency.h, which the RTL meets
to the cycle; the default precision; every device of configs/devices.yaml). The clock is the
routed Fmax of the UP5K build, {hw_clock} MHz (docs/results/hardware.md), assumed for the other
widths too, which have not been synthesised. The ensembles' width is their members' summed
(`carmen ensemble` stacks the members' hidden layers into one network, which runs as any
network of that width).

{hw_table}

The structures the data path cannot run yet, costed by `carmen hwmodel --hidden2 N` and
`--skip` with a proposed schedule that extends the RTL's (each hidden layer by output neuron, the
output layer by input; not the cycle model the RTL is held to). They are hardware work, listed
here with what each needs; this study has not trained them yet.

{proposed(run)}

## The chosen network through the data path

Every network above runs on the data path as it is (one hidden layer of sigmoids, {widths}
wide). The hardware stage (`scripts/carmen_study.py best`) takes the best network of the regime
where the verdict's best network wins the most cases (when none wins anywhere, the first
regime's). Here that is the regime {chosen['title']}, where it wins {chosen['wins']} of
{len(chosen['cases'])}. Its networks, by their mean WFE against L+A there:

{ranking}

That is `{chosen['name']}`, quantised at {manifest['precision_file']} on {manifest['lanes']}
lanes (`carmen quantize`):

{rom_images(run)}

The default precision study (`carmen qstudy --config configs/qstudy/default.yaml`) on this
network:

{precision_study(run)}

{cosim(run)}

Through the data path inside the Monte-Carlo (`carmen evaluate --hardware` on
`configs/eval/study_{chosen['stage']}.yaml`, {hw_frames:,} test frames a case): the quantised
network as {", ".join(f"`{n}` ({BACKENDS[n]})" for n in hw_names)}, paired with the float
network on the same frames.

{hw_eval}

"""


def report(run, smoke=False):
    gaps, noise, stale = load(run, "gaps"), load(run, "noise_gap"), load(run, "stale")
    nets, noisy = load(run, "nets_eval"), load(run, "nets_noise_eval")
    return (head_section(run, gaps, smoke) + before_networks(gaps, noise, stale)
            + networks_section(run, nets, noisy) + hardware_section(run)
            + f"## Commands\n\n{commands(run)}\n")


def main():
    args = sys.argv[1:]
    if len(args) == 2 and args[0] == "best":
        r = best(args[1])
        print(r["name"], r["stage"])
        return
    smoke = args[1:2] == ["--smoke"]
    if smoke:
        del args[1]
    if len(args) != 3 or args[0] != "report":
        sys.exit(__doc__)
    run, docs = args[1], args[2]
    text = report(run, smoke)
    path = os.path.join(docs, "carmen_study.md")
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)


if __name__ == "__main__":
    main()
