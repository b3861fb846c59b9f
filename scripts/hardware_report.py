#!/usr/bin/python3
"""Synthesises the CARMEN data path (rtl/) and writes docs/results/hardware.md and hardware.json.

Builds, for each configuration, a quantised network with `carmen quantize` (precision file, lane
count), whose carmen_core.vc holds carmen_core's parameters, generated from the data path's
contract (the same file the Verilator benches are built with), and runs

  iCE40 UP5K  yosys synth_ice40 -dsp -spram on carmen_ice40_top (weights in SPRAM: one a lane
              at the default formats, or one a lane pair at the UP5K formats, 8-bit w1), then
              nextpnr-ice40 --up5k --package sg48: LUT/FF/DSP/SPRAM/EBR use and routed Fmax;
  Xilinx xc7  yosys synth_xilinx -family xc7 on carmen_core (weights in block RAM): LUT, FF,
              DSP48E1, RAMB18/36 counts (synthesis only; no timing, the clock is stated).

Cycles per frame and latency come from each manifest's `schedule` (carmen_hls/latency.h, which
the RTL benches hold the RTL to, cycle for cycle). Frames per second = Fmax / interval cycles.

The network is the RTL benches' random CARMEN-shaped one (carmen_rtl_make_net, seed 11): with
the weights in SPRAM (loaded at run time) or in block RAM the resource counts do not depend on
the weight values, only on the formats: configs/precision/default.yaml's, and up5k.yaml's for
the 8-lane UP5K build, whose WFE cost the quantisation study measures (its `candidates`; read
from docs/results/quantisation.json).

Usage: scripts/hardware_report.py --build BUILD [--out docs/results] [--only up5k,xc7_l8,...]
       [--check]   (exit 1 unless every configuration meets its requirements, and write no
                    report; the ctest label `synth` runs this on up5k_l4, up5k_l8 and xc7_l8)
       scripts/hardware_report.py --render [--out docs/results]
                   (hardware.md again from hardware.json, the WFE costs read anew from
                    docs/results/quantisation.json: after a quantisation study, no synthesis)
"""

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent
RTL = HERE / "rtl"
DEFAULT_PRECISION = HERE / "configs" / "precision" / "default.yaml"
UP5K_PRECISION = HERE / "configs" / "precision" / "up5k.yaml"
# The quantisation study's results: the WFE cost of each build's formats (its `candidates`).
QSTUDY_JSON = HERE / "docs" / "results" / "quantisation.json"
# The loop rate the paper's CANARY experiment runs at (Osborn et al. 2012, section 5).
LOOP_RATE_HZ = 150.0
# The clock the Xilinx estimate states its latency at (not a timing result: Yosys does no
# timing analysis for xc7).
XC7_CLOCK_MHZ = 200.0
# The UP5K's resources; IO: the SG48 package's user pins (nextpnr counts the die's 96).
UP5K = {"LC": 5280, "DSP": 8, "SPRAM": 4, "EBR": 30, "IO": 39}


class ReportError(Exception):
    pass


def run(cmd, log, cwd=None, timeout=None):
    """Runs cmd, its output into log; raises ReportError naming the log on failure."""
    t0 = time.monotonic()
    with open(log, "w") as f:
        r = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, cwd=cwd, timeout=timeout)
    if r.returncode != 0:
        tail = Path(log).read_text(errors="replace").splitlines()[-15:]
        raise ReportError(f"{cmd[0]} failed (exit {r.returncode}), see {log}:\n" + "\n".join(tail))
    return time.monotonic() - t0


def weight_ram_code(name):
    """The code of a carmen_pkg::WeightRam* localparam (rtl/carmen_pkg.sv, the contract's)."""
    text = (RTL / "carmen_pkg.sv").read_text()
    m = re.search(r"localparam\s+int\s+unsigned\s+" + name + r"\s*=\s*(\d+)\s*;", text)
    if not m:
        raise ReportError(f"{RTL / 'carmen_pkg.sv'}: no localparam {name}")
    return int(m.group(1))


# What each weight arrangement puts where, for the report and the checks: SPRAMs a lane.
WEIGHT_RAMS = {
    "WeightRamBanks": ("block RAM", 0.0),
    "WeightRamIce40Spram": ("an SPRAM a lane", 1.0),
    "WeightRamIce40SpramPairs": ("an SPRAM a lane pair", 0.5),
}


def wfe_cost(precision):
    """The quantisation study's measurement of a precision file (its `candidates`), or None."""
    if not QSTUDY_JSON.exists():
        return None
    study = json.loads(QSTUDY_JSON.read_text())
    for c in study.get("candidates", []):
        if Path(c["label"]).name == Path(precision).name and "infeasible" not in c:
            return {"worst_increase_upper_nm": c["worst_increase_upper_nm"],
                    "worst_increase_upper_relative": c["worst_increase_upper_relative"],
                    "cases": {k: [v["increase_nm"], v["increase_err_nm"]]
                              for k, v in c["cases"].items()}}
    return None


def rtl_sources():
    """rtl/files.f: the sources in compilation order (lines ending in .sv)."""
    files = []
    for line in (RTL / "files.f").read_text().splitlines():
        line = line.strip()
        if line.endswith(".sv"):
            files.append(str(RTL / line))
    return files


def yosys_params(vc_file, extra):
    """carmen_core's parameters as a Yosys chparam argument list: the -G<Name>=<value> lines of
    the Verilator command file `carmen quantize` writes, a value a decimal, a bit (1'b0, 1'b1)
    or a string quoted for Verilator's -f reader."""
    args = []
    for line in Path(vc_file).read_text().splitlines():
        if not line.startswith("-G"):
            continue
        name, value = line[2:].split("=", 1)
        m = re.fullmatch(r'"\\"(.*)\\""', value)
        if m:
            args += ["-set", name, '"' + m.group(1) + '"']
            continue
        m = re.fullmatch(r"1'b([01])", value)
        n = int(m.group(1)) if m else int(value)
        # chparam takes no negative decimal: a 32-bit two's complement word for int parameters
        args += ["-set", name, f"32'h{n & 0xFFFFFFFF:08x}" if n < 0 else str(n)]
    for name, value in extra.items():
        args += ["-set", name, str(value)]
    return args


def cell_counts(stat_json, top):
    """Cell type -> count of the flattened top in a `stat -json` file."""
    data = json.loads(Path(stat_json).read_text())
    mods = data["modules"]
    key = "\\" + top if "\\" + top in mods else top
    if key not in mods:
        raise ReportError(f"{stat_json}: no module {top} (have {', '.join(mods)})")
    return {k.lstrip("\\"): v for k, v in mods[key]["num_cells_by_type"].items()}


def prepare(cfg, args, work):
    """Quantises the network for cfg; returns (manifest, its parameter file)."""
    net = work / "net.json"
    if not net.exists():
        run([str(args.build / "testbench" / "tools" / "carmen_rtl_make_net"), str(net), "11"],
            work / "make_net.log")
    qdir = work / cfg["name"]
    if qdir.exists():
        shutil.rmtree(qdir)
    run([str(args.build / "host" / "carmen"), "quantize", "--weights", str(net), "--precision",
         str(cfg["precision"]), "--lanes", str(cfg["lanes"]), "--out", str(qdir)],
        work / f"{cfg['name']}_quantize.log")
    manifest = json.loads((qdir / "manifest.json").read_text())
    return manifest, qdir / manifest["rtl_parameters"]["file"]


def synthesise(cfg, args, work):
    manifest, vc = prepare(cfg, args, work)
    name, top = cfg["name"], cfg["top"]
    stat = work / f"{name}_stat.json"
    netlist = work / f"{name}.json"
    chparam = " ".join(yosys_params(vc, {"WeightRam": weight_ram_code(cfg["weight_ram"])}))
    if cfg["target"] == "ice40":
        synth = f"synth_ice40 -dsp -spram -top {top} -json {netlist}"
    else:
        synth = f"synth_xilinx -family xc7 -flatten -top {top}"
    script = work / f"{name}.ys"
    script.write_text(
        f"read_verilog -defer -sv -I{RTL} {' '.join(rtl_sources())}\n"
        f"chparam {chparam} {top}\n"
        f"hierarchy -top {top}\n"
        f"{synth}\n"
        f"tee -q -o {stat} stat -json\n")
    print(f"  {name}: yosys ({cfg['target']}, {cfg['lanes']} lanes) ...", flush=True)
    t_syn = run(["yosys", "-q", "-l", str(work / f"{name}_yosys.log"), str(script)],
                work / f"{name}_yosys.out")
    cells = cell_counts(stat, top)
    sched = manifest["schedule"]
    result = {
        "name": name, "target": cfg["target"], "top": top, "lanes": cfg["lanes"],
        "weight_ram": cfg["weight_ram"],
        "precision": os.path.relpath(cfg["precision"], HERE), "formats": manifest["formats"],
        "wfe_cost": wfe_cost(cfg["precision"]),
        "schedule": sched, "cells": cells, "yosys_seconds": round(t_syn, 1),
    }
    if cfg["target"] == "ice40":
        print(f"  {name}: nextpnr-ice40 --up5k ...", flush=True)
        log = work / f"{name}_pnr.log"
        t_pnr = run(["nextpnr-ice40", "--up5k", "--package", "sg48", "--json", str(netlist),
                     "--asc", str(work / f"{name}.asc"), "--freq", str(cfg["target_mhz"]),
                     "--seed", "1", "--timing-allow-fail", "--log", str(log)],
                    work / f"{name}_pnr.out")
        text = log.read_text()
        fmax = re.findall(r"Max frequency for clock '[^']*': ([0-9.]+) MHz", text)
        if not fmax:
            raise ReportError(f"{log}: no 'Max frequency' line")
        used = {}
        # The last utilisation block is the placed design's.
        for kind, n, total in re.findall(r"Info:\s+(ICESTORM_\w+|SB_IO):\s+(\d+)/\s*(\d+)", text):
            used[kind] = (int(n), int(total))
        result.update({"fmax_mhz": float(fmax[-1]), "device_use": used,
                       "nextpnr_seconds": round(t_pnr, 1)})
        result["frames_per_second"] = result["fmax_mhz"] * 1e6 / sched["interval_cycles"]
    else:
        result["clock_mhz"] = XC7_CLOCK_MHZ
    return result


def checks(r):
    """The requirements a configuration must meet: (description, passed)."""
    c = r["cells"]
    out = []
    if r["target"] == "ice40":
        u = r["device_use"]
        out.append((f"{r['lanes']} MACs in SB_MAC16 (DSP)", c.get("SB_MAC16", 0) == r["lanes"]))
        spram = int(r["lanes"] * WEIGHT_RAMS[r["weight_ram"]][1])
        out.append((f"weights in {spram} SB_SPRAM256KA ({WEIGHT_RAMS[r['weight_ram']][0]})",
                    c.get("SB_SPRAM256KA", 0) == spram))
        for kind, limit in (("ICESTORM_LC", UP5K["LC"]), ("ICESTORM_DSP", UP5K["DSP"]),
                            ("ICESTORM_SPRAM", UP5K["SPRAM"]), ("ICESTORM_RAM", UP5K["EBR"]),
                            ("SB_IO", UP5K["IO"])):
            n = u.get(kind, (0, 0))[0]
            out.append((f"{kind} {n} <= {limit}", n <= limit))
        out.append((f"{r['frames_per_second']:.0f} frames/s >= {LOOP_RATE_HZ:.0f} Hz loop rate",
                    r["frames_per_second"] >= LOOP_RATE_HZ))
    else:
        out.append((f"{r['lanes']} MACs in DSP48E1", c.get("DSP48E1", 0) == r["lanes"]))
    return out


def configurations(only):
    cfgs = [{"name": "up5k_l4", "target": "ice40", "top": "carmen_ice40_top", "lanes": 4,
             "weight_ram": "WeightRamIce40Spram", "precision": DEFAULT_PRECISION,
             "target_mhz": 12},
            {"name": "up5k_l8", "target": "ice40", "top": "carmen_ice40_top", "lanes": 8,
             "weight_ram": "WeightRamIce40SpramPairs", "precision": UP5K_PRECISION,
             "target_mhz": 12}]
    for lanes in (8, 27, 216):
        cfgs.append({"name": f"xc7_l{lanes}", "target": "xc7", "top": "carmen_core",
                     "lanes": lanes, "weight_ram": "WeightRamBanks",
                     "precision": DEFAULT_PRECISION})
    if only:
        names = set(only.split(","))
        unknown = names - {c["name"] for c in cfgs}
        if unknown:
            raise ReportError(f"--only: unknown configuration(s) {', '.join(sorted(unknown))} "
                              f"(have {', '.join(c['name'] for c in cfgs)})")
        cfgs = [c for c in cfgs if c["name"] in names]
    return cfgs


def tool_versions():
    v = {}
    for tool, flag in (("yosys", "-V"), ("nextpnr-ice40", "--version")):
        r = subprocess.run([tool, flag], capture_output=True, text=True)
        v[tool] = (r.stdout + r.stderr).strip().splitlines()[0]
    return v


def wfe_sentence(r):
    """What the configuration's formats cost in WFE, as the quantisation study measured it."""
    w = r.get("wfe_cost")
    if w is None:
        return (f"Its formats ({r['precision']}) are not among the quantisation study's "
                f"candidates: WFE cost not measured.")
    cases = ", ".join(f"{k} {v[0]:+.3f} ± {v[1]:.3f}" for k, v in w["cases"].items())
    return (f"Its formats ({r['precision']}) cost at most {w['worst_increase_upper_nm']:.2f} nm "
            f"of WFE over the float network ({100 * w['worst_increase_upper_relative']:.2f}%, "
            f"+2 sigma; per case {cases} nm), measured by the quantisation study "
            f"(docs/results/quantisation.md, \"Named precision files\").")


def markdown(results, versions):
    ice = [r for r in results if r["target"] == "ice40"]
    xc7 = [r for r in results if r["target"] == "xc7"]
    L = []
    L.append("# CARMEN on FPGAs: synthesis results")
    L.append("")
    L.append("Generated by `bash scripts/hardware_report.sh` (scripts/hardware_report.py); do "
             "not edit.")
    L.append(f"Tools: {versions['yosys']}; {versions['nextpnr-ice40']}.")
    L.append("Network: the RTL benches' random CARMEN-shaped 216-216-27 network; formats: each "
             "configuration's precision file (configs/precision/default.yaml, the quantisation "
             "study's 0.5 nm set, unless the table says otherwise). Cycles come from the cycle "
             "model (carmen_hls/latency.h), which the Verilator benches hold the RTL to exactly; "
             "52,488 multiply-accumulates per frame.")
    L.append("")
    if ice:
        L.append("## Lattice iCE40 UltraPlus UP5K (SG48): the whole network on a 5-dollar FPGA")
        L.append("")
        L.append("`carmen_ice40_top` (slopes and weight bytes share one input bus: the SG48 has 39 "
                 "I/O pins), the weights in SB_SPRAM256KA filled through the weight-load port "
                 "after power-up (the bitstream cannot initialise SPRAM; carmen_weights): "
                 "up5k_l4 keeps each lane's W1 and W2 banks in one SPRAM; up5k_l8 keeps two "
                 "lanes' 8-bit W1 words side by side in each SPRAM word, the even lane's W2 after "
                 "them and the odd lane's W2 in EBR, so that all 8 SB_MAC16s run. The sigmoid "
                 "tables, h, b1, b2 and the slope buffer in EBR. Placed and routed by nextpnr "
                 "(seed 1); Fmax is nextpnr's post-route estimate.")
        L.append("")
        L.append("| config | lanes | precision | weights | logic cells | SB_LUT4 | flip-flops | "
                 "DSP (SB_MAC16) | SPRAM | EBR | I/O (SG48 pins) | Fmax (MHz) | cycles/frame | "
                 "latency (cycles) | latency at Fmax (us) | frames/s at Fmax |")
        L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in ice:
            u, c, s = r["device_use"], r["cells"], r["schedule"]
            ff = sum(v for k, v in c.items() if k.startswith("SB_DFF"))
            cell = lambda k: f"{u.get(k, (0, 0))[0]} / {u.get(k, (0, 0))[1]}"
            L.append(f"| {r['name']} | {r['lanes']} | {Path(r['precision']).name} | "
                     f"{WEIGHT_RAMS[r['weight_ram']][0]} | {cell('ICESTORM_LC')} | "
                     f"{c.get('SB_LUT4', 0)} | {ff} | {cell('ICESTORM_DSP')} | "
                     f"{cell('ICESTORM_SPRAM')} | {cell('ICESTORM_RAM')} | "
                     f"{u.get('SB_IO', (0, 0))[0]} / {UP5K['IO']} | {r['fmax_mhz']:.2f} | "
                     f"{s['interval_cycles']} | {s['latency_cycles']} | "
                     f"{s['latency_cycles'] / r['fmax_mhz']:.0f} | "
                     f"{r['frames_per_second']:.0f} |")
        L.append("")
        frame_ms = 1000 / LOOP_RATE_HZ
        for r in ice:
            latency_ms = r["schedule"]["latency_cycles"] / r["fmax_mhz"] / 1000
            L.append(f"- {r['name']}: {r['frames_per_second']:.0f} frames/s is "
                     f"{r['frames_per_second'] / LOOP_RATE_HZ:.1f} times CANARY's "
                     f"{LOOP_RATE_HZ:.0f} Hz loop rate; a reconstruction takes "
                     f"{latency_ms:.3f} ms, {100 * latency_ms / frame_ms:.1f}% of the "
                     f"{frame_ms:.2f} ms frame. " + wfe_sentence(r))
        L.append("")
    if xc7:
        L.append("## Xilinx 7-series estimate (synth_xilinx -family xc7, synthesis only)")
        L.append("")
        L.append(f"`carmen_core`, weights in block RAM initialised from the images. Yosys does "
                 f"no timing analysis for 7-series: the latency is stated at an assumed "
                 f"{XC7_CLOCK_MHZ:.0f} MHz clock, not measured.")
        L.append("")
        L.append("| config | lanes | LUT | FF | CARRY4 | DSP48E1 | RAMB36E1 | RAMB18E1 | "
                 "cycles/frame | MAC-bound | latency (cycles) | latency at "
                 f"{XC7_CLOCK_MHZ:.0f} MHz (us) | frames/s at {XC7_CLOCK_MHZ:.0f} MHz |")
        L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in xc7:
            c, s = r["cells"], r["schedule"]
            lut = sum(v for k, v in c.items() if re.fullmatch(r"LUT[1-6]", k))
            ff = sum(v for k, v in c.items() if re.fullmatch(r"FD[CPRSE]+", k))
            L.append(f"| {r['name']} | {r['lanes']} | {lut} | {ff} | {c.get('CARRY4', 0)} | "
                     f"{c.get('DSP48E1', 0)} | {c.get('RAMB36E1', 0)} | {c.get('RAMB18E1', 0)} | "
                     f"{s['interval_cycles']} | {s['mac_bound_cycles']} | {s['latency_cycles']} "
                     f"| {s['latency_cycles'] / XC7_CLOCK_MHZ:.2f} | "
                     f"{XC7_CLOCK_MHZ * 1e6 / s['interval_cycles']:.0f} |")
        L.append("")
    L.append("## Checks")
    L.append("")
    for r in results:
        for text, ok in checks(r):
            L.append(f"- {r['name']}: {text}: {'yes' if ok else 'NO'}")
    L.append("")
    L.append("Run times: " + ", ".join(
        f"{r['name']} yosys {r['yosys_seconds']:.0f} s" +
        (f" + nextpnr {r['nextpnr_seconds']:.0f} s" if "nextpnr_seconds" in r else "")
        for r in results) + ".")
    L.append("")
    return "\n".join(L)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", type=Path, help="a configured and built carmen tree")
    ap.add_argument("--render", action="store_true",
                    help="write hardware.md from OUT/hardware.json (WFE costs read anew), no synthesis")
    ap.add_argument("--out", type=Path, default=HERE / "docs" / "results",
                    help="where hardware.md and hardware.json go (default docs/results)")
    ap.add_argument("--work", type=Path, help="scratch directory (default BUILD/hardware)")
    ap.add_argument("--only", help="comma-separated configurations (default: all)")
    ap.add_argument("--check", action="store_true",
                    help="exit 1 unless every configuration meets its requirements; writes no report")
    args = ap.parse_args()
    if args.render:
        return render(args.out)
    if args.build is None:
        ap.error("--build is required (or --render)")
    args.build = args.build.resolve()
    work = (args.work or args.build / "hardware").resolve()
    work.mkdir(parents=True, exist_ok=True)
    for tool in ("yosys", "nextpnr-ice40", "cmake"):
        if shutil.which(tool) is None:
            raise ReportError(f"{tool} not found (scripts/setup.sh installs it)")
    make_net = args.build / "testbench" / "tools" / "carmen_rtl_make_net"
    for exe in (args.build / "host" / "carmen", make_net):
        if not exe.exists():
            raise ReportError(f"{exe} not found: build carmen first (scripts/build.sh)")
    results = []
    for cfg in configurations(args.only):
        results.append(synthesise(cfg, args, work))
    failed = False
    for r in results:
        for text, ok in checks(r):
            print(f"{r['name']}: {text}: {'ok' if ok else 'FAILED'}")
            failed = failed or not ok
    if args.check:
        return 1 if failed else 0
    write_report(args.out, results, tool_versions())
    return 1 if failed else 0


def write_report(out, results, versions):
    """hardware.md and hardware.json, each whole or not at all."""
    out.mkdir(parents=True, exist_ok=True)
    md, js = out / "hardware.md", out / "hardware.json"
    tmp_md, tmp_js = md.with_suffix(".md.tmp"), js.with_suffix(".json.tmp")
    tmp_md.write_text(markdown(results, versions))
    tmp_js.write_text(json.dumps({"tools": versions, "results": results}, indent=1) + "\n")
    os.replace(tmp_md, md)
    os.replace(tmp_js, js)
    print(f"wrote {md} and {js}")


def render(out):
    """The report again from its JSON, each configuration's WFE cost read anew."""
    js = out / "hardware.json"
    if not js.exists():
        raise ReportError(f"{js} not found: run the synthesis first")
    data = json.loads(js.read_text())
    for r in data["results"]:
        r["wfe_cost"] = wfe_cost(HERE / r["precision"])
    write_report(out, data["results"], data["tools"])
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except ReportError as e:
        print(f"hardware_report: {e}", file=sys.stderr)
        sys.exit(2)
