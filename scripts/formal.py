#!/usr/bin/python3
"""Proves carmen_core's streaming handshake and buffering by bounded model checking.

The proof of docs/reliability.md ("Formal proof of the streaming handshake"). Builds the proof's
configuration, a tiny network (carmen_rtl_make_net's random network of shape 4-3-3) quantised by
`carmen quantize --lanes 2` at testbench/formal/precision.yaml, whose carmen_core.vc gives
carmen_core's parameters and whose manifest the cycle model's interval and latency; reads rtl/
(as synthesis does) and the harness testbench/formal/carmen_core_props.sv (read_verilog
-formal) into Yosys, writes one SMT-LIB model per group of properties and runs yosys-smtbmc
with z3:

  stream     bounded proof of the stream properties (CheckStream) to --depth cycles after
             reset, the lanes cut (their outputs free: a sound over-approximation). Yosys checks
             that the cut reaches no property but the three that hold for any data
             (DATA_PROPERTIES): every other one, and every cover, reads control only, which no
             data value changes;
  covers     every cover of CheckStream reached within --cover-depth (on the same model);
  reference  bounded proof of the reference comparison (CheckReference: two whole cores) to
             --reference-depth cycles, and its cover reached.

Prints the depth each proof reached and its time. Exit 0: every assertion holds to its depth and
every cover is reached; 1: an assertion fails (its trace in WORK/<proof>.vcd), a cover is not
reached or a tool fails; 2: bad usage.

Usage: scripts/formal.py --build BUILD [--work DIR] [--depth N] [--cover-depth N]
                         [--reference-depth N] [--only stream,covers,reference]
                         [--shape N_IN,N_HIDDEN,N_OUT] [--lanes L]
"""

import argparse
import json
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

from hardware_report import ReportError, rtl_sources, run, yosys_params

HERE = Path(__file__).resolve().parent.parent
RTL = HERE / "rtl"
FORMAL = HERE / "testbench" / "formal"
HARNESS = FORMAL / "carmen_core_props.sv"
TOP = "carmen_core_props"

# The proof's configuration: the smallest network that takes every path of the handshake and
# buffering: two lane groups (groups after the first read the slope buffer), a layer-2 bubble
# (G = 2 < MacDepth + ActDepth), a padding neuron (3 hidden units on 2 x 2 lane slots), a
# one-level adder tree, a 3-deep output FIFO, and NumInputs = NumLanes + 2, the fewest slopes in
# which the bias chain reloads within a group. Tiny formats keep the solver's arithmetic small;
# no control signal of the core depends on a format.
SHAPE = (4, 3, 3)
LANES = 2
SEED = 11
PRECISION = FORMAL / "precision.yaml"

# The harness's Check values (carmen_core_props.sv).
CHECK_STREAM = 0
CHECK_REFERENCE = 1
# The stream properties that read the data path's words (the Zernike held while stalled, the
# sticky saturation flags in reset, the FIFO scoreboard): each holds whatever the words are.
DATA_PROPERTIES = ("zernike_held", "reset_status", "fifo_word_kept")
# Default depths (cycles from the first, in reset): docs/reliability.md gives each one's time.
DEPTH = 40
COVER_DEPTH = 80
REFERENCE_DEPTH = 50


def quantise(build, shape, lanes, work):
    """The proof's network; returns (manifest, its carmen_core.vc)."""
    net = work / "net.json"
    run([str(build / "testbench" / "tools" / "carmen_rtl_make_net"), str(net), str(SEED),
         "shape"] + [str(n) for n in shape], work / "make_net.log")
    qdir = work / "net"
    if qdir.exists():
        shutil.rmtree(qdir)
    run([str(build / "host" / "carmen"), "quantize", "--weights", str(net), "--precision",
         str(PRECISION), "--lanes", str(lanes), "--out", str(qdir)], work / "quantize.log")
    manifest = json.loads((qdir / "manifest.json").read_text())
    return manifest, qdir / manifest["rtl_parameters"]["file"]


def harness_parameters(manifest, vc, own, work):
    """chparam arguments for the harness: each of its parameters (Yosys lists them) from `own`
    (the script's: Check, CoverLaterFrame), the `.vc` (same name) or the manifest's schedule
    (interval_cycles -> IntervalCycles)."""
    listing = work / "harness_parameters.log"
    run(["yosys", "-p", f"read_verilog -sv -I{RTL} {RTL / 'carmen_pkg.sv'}; "
         f"read_verilog -defer -formal -sv -I{RTL} {HARNESS}; chparam -list"], listing)
    text = listing.read_text()
    names = re.findall(r"^  (\w+)$", text.split(f"$abstract\\{TOP}:", 1)[1], re.MULTILINE)
    args = yosys_params(vc, {})
    core = {args[i + 1]: args[i + 2] for i in range(0, len(args), 3)}
    schedule = {"".join(w.capitalize() for w in k.split("_")): str(v)
                for k, v in manifest["schedule"].items() if isinstance(v, int)}
    out = []
    for name in names:
        value = own.get(name, core.get(name, schedule.get(name)))
        if value is None:
            raise ReportError(f"{HARNESS}: parameter {name} is neither the script's nor in {vc} "
                              "nor in the manifest's schedule")
        out += ["-set", name, str(value)]
    return out


def harness_probes():
    """The harness's probe_<name> wires: (name, the u_core signal it reads)."""
    names = sorted(set(re.findall(r"\bprobe_(\w+)", HARNESS.read_text())))
    return [(n, n.replace("__", ".")) for n in names]


def write_model(name, check, cut_lanes, core_params, harness_params, work):
    """Yosys: rtl/ and the harness -> WORK/<name>.smt2 (returns its path)."""
    smt2 = work / f"{name}.smt2"
    probes = "".join(f"select -assert-count 1 w:u_core.{p}\nconnect -set probe_{w} u_core.{p}\n"
                     for w, p in harness_probes())
    cut = "cutpoint *carmen_lane\n" if cut_lanes else ""
    # Bit-level cones (gates, one-bit wires) of the cut points' free values: they must reach no
    # assertion or cover but DATA_PROPERTIES.
    cone = ("design -save model\ntechmap\nsplitnets\nselect -assert-none t:$anyseq %co* "
            "t:$assert t:$cover %u %i " + " ".join(f"c:{p}" for p in DATA_PROPERTIES) +
            " %u" * (len(DATA_PROPERTIES) - 1) + " %d\ndesign -load model\n") if cut_lanes else ""
    script = work / f"{name}.ys"
    script.write_text(
        # rtl/ as synthesis reads it (its own assertions are Verilator's, which Yosys does not
        # parse), the harness with -formal
        f"read_verilog -defer -sv -DSYNTHESIS -I{RTL} {' '.join(rtl_sources())}\n"
        f"read_verilog -defer -formal -sv -I{RTL} {HARNESS}\n"
        f"chparam {' '.join(core_params)} carmen_core\n"
        f"chparam {' '.join(harness_params)} {TOP}\n"
        f"hierarchy -top {TOP}\n"
        "proc\n"
        f"{cut}"
        "flatten\n"
        # the harness's probes of u_core's internals (Yosys 0.23 has no hierarchical
        # references); an unconnected probe would be a free input, which check -assert refuses
        f"{probes}"
        "opt_clean\n"
        "check -assert\n"
        # memories as registers (pure bit-vectors: z3 solves QF_BV far faster than arrays); a read
        # past the last word of a memory of no power-of-two depth, which the RTL never does,
        # returns anything
        "memory_map\n"
        f"{cone}"
        "setundef -undriven -anyseq\n"
        "async2sync\n"
        "opt -keepdc -fast\n"
        "dffunmap\n"
        f"tee -q -o {work / (name + '_stat.txt')} stat\n"
        f"write_smt2 -wires {smt2}\n")
    run(["yosys", "-q", "-l", str(work / f"{name}_yosys.log"), str(script)],
        work / f"{name}_yosys.out")
    return smt2


def smtbmc(name, smt2, depth, cover, work):
    """yosys-smtbmc with z3 on a model; returns (passed, report lines, seconds).

    --unroll: smtbmc instantiates the transition function step by step itself (z3 4.8.12 takes
    exponential time to read Yosys's nested define-funs); --logic QF_BV: memories are registers.
    """
    log = work / f"{name}.log"
    cmd = ["yosys-smtbmc", "-s", "z3", "--unroll", "--logic", "QF_BV", "--noprogress",
           "-t", str(depth), "--dump-vcd", str(work / (f"{name}_%.vcd" if cover else
                                                          f"{name}.vcd"))]
    if cover:
        cmd.append("-c")
    t0 = time.monotonic()
    with open(log, "w") as f:
        r = subprocess.run(cmd + [str(smt2)], stdout=f, stderr=subprocess.STDOUT)
    seconds = time.monotonic() - t0
    text = log.read_text(errors="replace")
    status = re.findall(r"Status: (\w+)", text)
    if not status:
        raise ReportError(f"yosys-smtbmc gave no status (exit {r.returncode}), see {log}")
    lines = []
    for m in re.finditer(r"Assert failed in \S+ (\S+)", text):
        lines.append(f"assertion {m.group(1)} fails (trace {work / (name + '.vcd')})")
    for m in re.finditer(r"Reached cover statement at (\S+) in step (\d+)", text):
        lines.append(f"cover {m.group(1)} reached in step {m.group(2)}")
    for m in re.finditer(r"Unreached cover statement at (\S+)\.", text):
        lines.append(f"cover {m.group(1)} NOT reached within {depth} steps")
    return status[-1] == "PASSED", lines, seconds


def count_cells(work, name, kind):
    """Number of $assert / $cover / $assume cells in a model's statistics."""
    m = re.search(rf"\${kind}\s+(\d+)", (work / f"{name}_stat.txt").read_text())
    return int(m.group(1)) if m else 0


def parse_args():
    """The command line, checked (exits 2 on bad usage)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", type=Path, required=True, help="a built carmen tree")
    ap.add_argument("--work", type=Path, help="scratch directory (default BUILD/formal)")
    ap.add_argument("--depth", type=int, default=DEPTH,
                    help=f"cycles of the stream proof (default {DEPTH})")
    ap.add_argument("--cover-depth", type=int, default=COVER_DEPTH,
                    help=f"cycles within which every cover must be reached (default {COVER_DEPTH})")
    ap.add_argument("--reference-depth", type=int, default=REFERENCE_DEPTH,
                    help=f"cycles of the reference proof (default {REFERENCE_DEPTH})")
    ap.add_argument("--only", default="stream,covers,reference",
                    help="comma-separated proofs (default: stream,covers,reference)")
    ap.add_argument("--shape", default=",".join(map(str, SHAPE)),
                    help="another network shape N_IN,N_HIDDEN,N_OUT (default: the proof's, "
                         f"{','.join(map(str, SHAPE))})")
    ap.add_argument("--lanes", type=int, default=LANES,
                    help=f"another lane count (default: the proof's, {LANES})")
    args = ap.parse_args()
    if not re.fullmatch(r"[1-9][0-9]{0,2},[1-9][0-9]{0,2},[1-9][0-9]{0,2}", args.shape):
        ap.error(f"--shape: '{args.shape}' is not N_IN,N_HIDDEN,N_OUT (each in [1, 999])")
    args.shape = tuple(int(n) for n in args.shape.split(","))
    if not 1 <= args.lanes <= args.shape[1]:
        ap.error(f"--lanes: {args.lanes} is not in [1, N_HIDDEN = {args.shape[1]}]")
    args.proofs = args.only.split(",")
    unknown = set(args.proofs) - {"stream", "covers", "reference"}
    if unknown:
        ap.error(f"--only: unknown proof(s) {', '.join(sorted(unknown))} "
                 "(have stream, covers, reference)")
    for flag in ("depth", "cover_depth", "reference_depth"):
        if not 1 <= getattr(args, flag) <= 1000:
            ap.error(f"--{flag.replace('_', '-')}: {getattr(args, flag)} is not in [1, 1000]")
    args.build = args.build.resolve()
    args.work = (args.work or args.build / "formal").resolve()
    for tool in ("yosys", "yosys-smtbmc", "z3"):
        if shutil.which(tool) is None:
            ap.error(f"{tool} not found (scripts/setup.sh installs it)")
    for exe in (args.build / "host" / "carmen",
                args.build / "testbench" / "tools" / "carmen_rtl_make_net"):
        if not exe.exists():
            ap.error(f"--build: {exe} not found: build carmen first (scripts/build.sh)")
    return args


def plan(args):
    """The proofs to run: (proof, model name, check, cut lanes, depth, cover mode)."""
    runs = []
    if "stream" in args.proofs:
        runs.append(("stream", "stream_cut", CHECK_STREAM, True, args.depth, False))
    if "covers" in args.proofs:
        runs.append(("covers", "stream_cut", CHECK_STREAM, True, args.cover_depth, True))
    if "reference" in args.proofs:
        runs.append(("reference", "reference", CHECK_REFERENCE, False, args.reference_depth,
                     False))
        runs.append(("reference cover", "reference", CHECK_REFERENCE, False,
                     args.reference_depth, True))
    return runs


def main():
    args = parse_args()
    work = args.work
    work.mkdir(parents=True, exist_ok=True)
    manifest, vc = quantise(args.build, args.shape, args.lanes, work)
    core = yosys_params(vc, {})
    sched = manifest["schedule"]
    print(f"formal: carmen_core {'-'.join(map(str, args.shape))}, {args.lanes} lanes, "
          f"{PRECISION.name}: interval {sched['interval_cycles']}, latency "
          f"{sched['latency_cycles']} cycles")
    # The core's second frame is out at the earliest after the reset, the bias chain's first load
    # (NumLanes + 2 cycles: s_ready_o rises the cycle after) and the latency plus an interval.
    second_frame = args.lanes + 3 + sched["latency_cycles"] + sched["interval_cycles"]
    own = {"CoverLaterFrame": int(args.reference_depth > second_frame)}
    models = {}
    failed = False
    for proof, model, check, cut, depth, cover in plan(args):
        if model not in models:
            own["Check"] = check
            models[model] = write_model(model, check, cut, core,
                                        harness_parameters(manifest, vc, own, work), work)
        name = proof.replace(" ", "_")
        ok, lines, seconds = smtbmc(name, models[model], depth, cover, work)
        what = (f"{count_cells(work, model, 'cover')} covers" if cover else
                f"{count_cells(work, model, 'assert')} assertions")
        verdict = ("all reached" if cover else f"hold for {depth} cycles") if ok else "FAILED"
        print(f"formal: {proof}: {what}, {verdict} ({seconds:.0f} s)", flush=True)
        for line in lines:
            if not ok or cover:
                print(f"  {line}")
        failed = failed or not ok
    return 1 if failed else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except ReportError as e:
        print(f"formal: {e}", file=sys.stderr)
        sys.exit(1)
