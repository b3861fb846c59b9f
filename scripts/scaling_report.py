#!/usr/bin/python3
"""Writes docs/results/scaling.md: what the CARMEN data path costs from CANARY to an ELT.

Runs `carmen hwmodel --json` for each system below, twice: once to learn the fewest lanes that
meet its loop rate at its clock (lanes_needed), then at that lane count, and renders the
estimates (cycles from the cycle model, memories and RAM blocks, DSPs and logic scaled from the
synthesised points of docs/results/hardware.json, device fits from configs/devices.yaml) as a
Markdown table with what breaks first and what a design would have to change.

Usage: scripts/scaling_report.py --carmen build/host/carmen [--out docs/results]
"""

import argparse
import json
import math
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent

# The systems. Valid subapertures are counted by the simulator's rule (carmen::sim::PupilGrid:
# a subaperture is valid when at least half of it is lit by the annular pupil of the given
# central obscuration). hidden = slopes, the paper's choice for CARMEN, unless a row says not.
SYSTEMS = [
    {"name": "CANARY (UP5K build)",
     "why": "the paper's system: 3 NGS WFS of 7x7 (36 valid), 216-216-27, 4 lanes on the "
            "iCE40 UP5K at its routed Fmax, CANARY's 150 Hz",
     "args": [], "lanes": "given"},
    {"name": "10 m MOAO",
     "why": "4 WFS of 20x20 on a 10 m pupil with a 20% obscuration; 300 modes: a 20x20 "
            "Shack-Hartmann drives about pi/4 x 21^2 = 346 actuators of a Fried-geometry DM, "
            "and Noll modes 2-300 reach radial order 23; 500 Hz at the 200 MHz xc7 clock",
     "args": ["--wfs", "4", "--subaps", "20", "--obscuration", "0.2", "--modes", "300",
              "--clock-mhz", "200", "--loop-rate-hz", "500"]},
    {"name": "10 m MOAO, hidden 512",
     "why": "the same with a 512-unit hidden layer (a sixth of the slopes)",
     "args": ["--wfs", "4", "--subaps", "20", "--obscuration", "0.2", "--modes", "300",
              "--hidden", "512", "--clock-mhz", "200", "--loop-rate-hz", "500"]},
    {"name": "ELT MOAO",
     "why": "6 LGS WFS of 74x74 on the ELT's 39 m pupil (28% obscuration); 4,000 modes, about "
            "the actuators of a 75x75 Fried-geometry DM inside the annulus "
            "(pi/4 x 75^2 x (1 - 0.28^2) = 4,070); 500 Hz at 200 MHz",
     "args": ["--wfs", "6", "--subaps", "74", "--obscuration", "0.28", "--modes", "4000",
              "--clock-mhz", "200", "--loop-rate-hz", "500"]},
    {"name": "ELT MOAO, hidden 4000",
     "why": "the same with a hidden layer as wide as the modes",
     "args": ["--wfs", "6", "--subaps", "74", "--obscuration", "0.28", "--modes", "4000",
              "--hidden", "4000", "--clock-mhz", "200", "--loop-rate-hz", "500"]},
]


class ReportError(Exception):
    pass


def hwmodel(carmen, args):
    cmd = [str(carmen), "hwmodel", "--json"] + args
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise ReportError(f"{' '.join(cmd)} failed (exit {r.returncode}): {r.stderr.strip()}")
    return json.loads(r.stdout), cmd


def estimate(carmen, system):
    """The estimate at the system's lanes: given, or the fewest meeting its loop rate."""
    first, cmd = hwmodel(carmen, system["args"])
    if system.get("lanes") == "given":
        return first, cmd[1:]
    lanes = first["lanes_needed"] or first["system"]["hidden"]
    e, cmd = hwmodel(carmen, system["args"] + ["--lanes", str(lanes)])
    return e, cmd[1:]


def use(e, device, resource):
    for d in e["devices"]:
        if d["name"] == device:
            for u in d["uses"]:
                if u["resource"] == resource:
                    return u
    raise ReportError(f"no {resource} of {device} in the estimate")


def smallest_fit(e):
    fits = [d["name"] for d in e["devices"] if d["fits"]]
    return fits[0] if fits else "none"


def largest_xc7(e):
    return max((d for d in e["devices"] if d["family"] == "xc7"),
               key=lambda d: use(e, d["name"], "DSP48E1")["have"])


def breaks(e):
    """(what breaks first on the largest device, the overuse ratios)."""
    big = largest_xc7(e)
    over = []
    for u in big["uses"]:
        if u["need"] > u["have"]:
            over.append((u["resource"], u["need"] / u["have"]))
    over.sort(key=lambda x: -x[1])
    return big["name"], over


def changes(e):
    """What a design would have to change, from the estimate's numbers."""
    big, over = breaks(e)
    if not over:
        return f"nothing: it fits {smallest_fit(e)}"
    out = []
    names = [r for r, _ in over]
    stream = e["bandwidth"]["offchip_weight_stream_gbit_per_s"]
    mems = e["bandwidth"]["offchip_memories"]
    if "RAMB36" in names:
        enough = [m["name"] for m in mems if m["gbit_per_s"] >= stream]
        if enough:
            out.append(f"weights off chip, streamed into the lanes instead of read from "
                       f"their banks: every weight once a frame is {stream:,.0f} Gbit/s, "
                       f"within {enough[0]}")
        else:
            top = max(mems, key=lambda m: m["gbit_per_s"])
            out.append(f"weights off chip are no way out: {stream:,.0f} Gbit/s is "
                       f"{stream / top['gbit_per_s']:.0f} times {top['name']}; the weights "
                       f"themselves must shrink (layer sparsity: a hidden unit seeing only the "
                       f"subapertures of its own part of the volume, or a narrower hidden layer)")
    if "DSP48E1" in names:
        dsp = use(e, big, "DSP48E1")
        out.append(f"more devices: {dsp['need']:,.0f} lanes' DSP48E1 are "
                   f"{math.ceil(dsp['need'] / dsp['have'])} {big}s")
    if "LUT" in names or "FF" in names:
        out.append("logic as well as DSPs split over devices")
    return "; ".join(out)


def fmt_int(x):
    return f"{x:,.0f}"


def row(system, e):
    s, c, m = e["system"], e["cycles"], e["weight_memory"]
    big, over = breaks(e)
    broke = ", ".join(f"{r} x{k:.3g}" for r, k in over) if over else f"nothing on {big}"
    grid = (f"{s['wfs']} x {s['subaps']}x{s['subaps']} ({s['valid_subaps_per_wfs']})"
            if s["valid_subaps_per_wfs"] else "-")
    return (f"| {system['name']} | {grid} | {fmt_int(s['slopes'])} | {fmt_int(s['hidden'])} | "
            f"{fmt_int(s['modes'])} | {fmt_int(e['macs_per_frame'])} | {s['loop_rate_hz']:g} | "
            f"{s['clock_mhz']:g} | {fmt_int(s['lanes'])} | {fmt_int(c['interval_cycles'])} | "
            f"{e['latency_us']:,.1f} | {m['network_weight_bits'] / 1e6:,.2f} | "
            f"{fmt_int(m['xc7']['RAMB36_equivalent'])} | "
            f"{fmt_int(use(e, big, 'DSP48E1')['need'])} | "
            f"{fmt_int(e['bandwidth']['weight_read_bits_per_cycle'])} | {smallest_fit(e)} | "
            f"{e['bandwidth']['offchip_weight_stream_gbit_per_s']:,.1f} | {broke} |")


def reading(results):
    """The paragraph under the table, its numbers from the estimates."""
    by = {system["name"]: e for system, e, _ in results}
    ten, ten_h, elt, elt_h = (by["10 m MOAO"], by["10 m MOAO, hidden 512"], by["ELT MOAO"],
                              by["ELT MOAO, hidden 4000"])
    big = breaks(ten)[0]
    ram = use(ten, big, "RAMB36")
    reads = max(use(e, breaks(e)[0], "RAM read bits a cycle")["need"] /
                use(e, breaks(e)[0], "RAM read bits a cycle")["have"] for _, e, _ in results)
    hbm = max(ten["bandwidth"]["offchip_memories"], key=lambda m: m["gbit_per_s"])
    return [
        "Weight memory grows as slopes x hidden: with hidden = slopes, as the square of the "
        "subapertures. It is the first wall: the 10 m system's weights "
        f"({ten['weight_memory']['network_weight_bits'] / 1e6:.0f} Mbit) need "
        f"{ram['need']:,.0f} RAMB36, {ram['need'] / ram['have']:.1f} times {big}'s, while its "
        f"MACs take {ten['system']['lanes']} lanes (DSP48E1) at "
        f"{ten['system']['loop_rate_hz']:g} Hz. The MACs grow the same way, so the ELT-size "
        f"CARMEN with hidden = slopes needs {elt['system']['lanes']:,} lanes as well, and "
        "streaming its weights once a frame takes "
        f"{elt['bandwidth']['offchip_weight_stream_gbit_per_s']:,.0f} Gbit/s, "
        f"{elt['bandwidth']['offchip_weight_stream_gbit_per_s'] / hbm['gbit_per_s']:.0f} times "
        f"{hbm['name']}. A narrower hidden layer brings the 10 m system onto one part "
        f"({smallest_fit(ten_h)}), and the ELT's lanes too ({elt_h['system']['lanes']} "
        "DSP48E1) with its weights streamed from HBM "
        f"({elt_h['bandwidth']['offchip_weight_stream_gbit_per_s']:,.0f} Gbit/s), which the "
        "data path cannot do today: its lanes read their own banks, filled once. Beyond that "
        "the network itself must be sparse: a tomographic hidden unit needs the subapertures "
        "that see its part of the turbulence, not all of them.",
        "",
        "On-chip bandwidth never breaks first: in every row the weight reads are at most "
        f"{reads:.0%} of the largest part's block-RAM ports, a lane reading one 12-bit word a "
        "cycle and a RAMB36 serving 72 bits. The lanes are the fewest for the loop rate, so "
        "the latency is close to a frame; more lanes cut it in proportion. The per-lane "
        "banking costs little memory: the banks are padded to whole groups of lanes, so the "
        "bits as built exceed the network's by the padding and one sigmoid table a lane.",
    ]


def markdown(results, revision):
    L = ["# What the CARMEN data path costs, from CANARY to an ELT", "",
         "Generated by `bash scripts/scaling_report.sh` (scripts/scaling_report.py) from "
         f"`carmen hwmodel --json`; do not edit. Source revision {revision}.", "",
         "Valid subapertures are counted by the simulator's rule (carmen::sim::PupilGrid: "
         "at least half of a subaperture lit by the annular pupil), 2 slopes each. "
         "Cycles are the cycle model's (carmen_hls/latency.h, which the RTL meets exactly); "
         "memories are rtl/'s (each lane's W1 and W2 banks, sigmoid table and h, the slope "
         "buffer, b1, b2, the output FIFO) mapped to RAM blocks by the rules Yosys followed at "
         "the synthesised points; DSPs one a lane; LUTs and flip-flops a line through the "
         "Xilinx points of [hardware.md](hardware.md) (within "
         f"{results[0][1]['logic_margin'] * 100:.0f}% of each). Formats: "
         "configs/precision/default.yaml (12-bit weights; an exact accumulator's width is the "
         "bound for any weights). Lanes: the fewest whose interval meets the loop rate at the "
         "clock (CANARY: its synthesised 4). Weight memory: the network's words (W1, W2, "
         "biases, sigmoid table); RAMB36: the xc7 block RAMs as built (RAMB18 counted as "
         "halves); DSP48E1, what breaks: on the largest part of configs/devices.yaml "
         "(xc7vx690t: 3,600 DSP48E1, 1,470 RAMB36 = 52.9 Mbit); weight reads: lanes x 12 "
         "bits, one word a lane a cycle, against 72 bits a RAMB36; off chip: every weight read "
         "once a frame at the loop rate.", "",
         "| system | WFS x grid (valid) | slopes | hidden | modes | MACs/frame | loop (Hz) | "
         "clock (MHz) | lanes | cycles/frame | latency (us) | weights (Mbit) | RAMB36 | "
         "DSP48E1 | weight reads (bits/cycle) | smallest device that fits | off-chip stream "
         "(Gbit/s) | over on the largest part |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for system, e, _ in results:
        L.append(row(system, e))
    L += ["", "## The systems, what breaks first and what would have to change", ""]
    for system, e, cmd in results:
        big, over = breaks(e)
        first = (f"{over[0][0]} breaks first ({over[0][1]:.3g} times {big}'s)"
                 if over else f"nothing breaks on {big}")
        L.append(f"- **{system['name']}** ({system['why']}; `carmen {' '.join(cmd)}`): "
                 f"{first}. Change: {changes(e)}.")
    L += ["", "## Reading the table", ""] + reading(results) + [""]
    return "\n".join(L)


def revision():
    """The last commit of the sources (the report itself aside, so that committing it changes
    nothing), marked when the tracked sources differ from it."""
    sources = ["--", ".", ":(exclude)docs/results/scaling.md"]
    r = subprocess.run(["git", "-C", str(HERE), "log", "-1", "--format=%h", "--abbrev=12"] +
                       sources, capture_output=True, text=True)
    if r.returncode != 0:
        return "unknown"
    d = subprocess.run(["git", "-C", str(HERE), "diff", "--quiet", "HEAD"] + sources)
    return r.stdout.strip() + (" with uncommitted changes" if d.returncode != 0 else "")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--carmen", type=Path, required=True, help="the carmen executable")
    ap.add_argument("--out", type=Path, default=HERE / "docs" / "results",
                    help="where scaling.md goes (default docs/results)")
    args = ap.parse_args()
    if not args.carmen.exists():
        raise ReportError(f"{args.carmen} not found: build carmen first (scripts/build.sh)")
    results = []
    for system in SYSTEMS:
        e, cmd = estimate(args.carmen, system)
        results.append((system, e, cmd))
        print(row(system, e))
    args.out.mkdir(parents=True, exist_ok=True)
    out = args.out / "scaling.md"
    tmp = out.with_suffix(".md.tmp")
    tmp.write_text(markdown(results, revision()))
    os.replace(tmp, out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except ReportError as e:
        print(f"scaling_report: {e}", file=sys.stderr)
        sys.exit(2)
