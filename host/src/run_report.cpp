// report.md of `carmen run` (carmen/host/run.h): rendering only. Everything it states comes
// from run.json and the documents the stages wrote (results.json, the manifest, the cosim
// report) or docs/results/hardware.json (the synthesised configurations), compiled in.
#include <algorithm>
#include <cmath>
#include <string>

#include "carmen/host/run.h"
#include "carmen/quant/contract.h"
#include "carmen/quant/fixed.h"
#include "text_format.h"

namespace carmen::host {

namespace {

using json = nlohmann::json;
using detail::fmt;

/// CANARY's loop rate (the paper, sec. 2: 150 Hz): what a reconstruction's latency is
/// compared with.
constexpr double kCanaryLoopHz = 150.0;

const json* stage(const json& in, const std::string& name) {
  for (const json& s : in["stages"])
    if (s["stage"] == name) return &s;
  return nullptr;
}

std::string intro(const json& in) {
  std::string md = "# carmen run: " + in["name"].get<std::string>() + "\n\n";
  md += "Made by `" + in["command"].get<std::string>() + "` from " +
        (in["embedded_config"].get<bool>() ? "the embedded default (written to " : "") + "`" +
        in["config"].get<std::string>() + "`" + (in["embedded_config"].get<bool>() ? ")" : "") +
        "; carmen " + in["carmen"].get<std::string>() + ", source revision " +
        in["source_revision"].get<std::string>() + ".\n\n";
  return md;
}

std::string stages_table(const json& in) {
  std::string md = "## What was run\n\n";
  if (const json* t = stage(in, "training")) {
    const json& s = (*t)["summary"];
    md += "CARMEN was trained on `" + s["scenario"].get<std::string>() + "` (" +
          std::to_string(s["frames"].get<long>()) + " frames at " +
          std::to_string(s["altitudes"].get<long>()) + " single-layer altitudes) for " +
          std::to_string(s["epochs"].get<long>()) + " epochs (best " +
          std::to_string(s["best_epoch"].get<long>()) + ", at most " +
          std::to_string(s["max_epochs"].get<long>()) + "): validation error " +
          fmt(s["validation_rmse_nm"].get<double>(), 2) + " nm rms per mode.\n\n";
  }
  md += "| stage | what | time |\n| --- | --- | --- |\n";
  for (const json& s : in["stages"])
    md += "| " + s["stage"].get<std::string>() + " | " + s["what"].get<std::string>() + " | " +
          (s["reused"].get<bool>()
               ? "reused (" + fmt(s["seconds"].get<double>(), 1) + " s when it ran)"
               : fmt(s["seconds"].get<double>(), 1) + " s") +
          " |\n";
  return md + "\n";
}

std::string metrics_table(const json& c) {
  std::string md =
      "| reconstructor | WFE (nm) | Monte-Carlo error (nm) | Strehl | FWHM (arcsec) | "
      "EE50 diameter (arcsec) |\n| --- | --- | --- | --- | --- | --- |\n";
  for (const json& name : c["order"]) {
    const json& r = c["reconstructors"][name.get<std::string>()];
    md += "| " + name.get<std::string>() + " | " + fmt(r["wfe_nm"].get<double>(), 1) + " | " +
          fmt(r["wfe_err_nm"].get<double>(), 1) + " | " + fmt(r["strehl"].get<double>(), 3) +
          " | " + fmt(r["fwhm_arcsec"].get<double>(), 3) + " | " +
          fmt(r["e50d_arcsec"].get<double>(), 3) + " |\n";
  }
  return md;
}

/// Residual variance per mode: one row per Noll mode, one column per reconstructor.
std::string modes_table(const json& c) {
  std::vector<std::string> cols;
  for (const json& n : c["order"])
    if (n != "ideal" && c["reconstructors"][n.get<std::string>()].contains("mode_var_nm2"))
      cols.push_back(n.get<std::string>());
  std::string header = "| Noll mode |", rule = "| --- |";
  for (const auto& n : cols) {
    header += " " + n + " |";
    rule += " --- |";
  }
  std::string md = header + "\n" + rule + "\n";
  const std::size_t nmode = c["reconstructors"][cols.front()]["mode_var_nm2"].size();
  for (std::size_t m = 0; m < nmode; ++m) {
    md += "| " + std::to_string(m + 2) + " |";  // modes 2..28: piston is not reconstructed
    for (const auto& n : cols)
      md += " " + fmt(c["reconstructors"][n]["mode_var_nm2"][m].get<double>(), 0) + " |";
    md += "\n";
  }
  return md;
}

std::string evaluation(const json& in) {
  if (!in.contains("results")) return "";
  const json& res = in["results"];
  std::string md = "## The reconstructors in the Monte-Carlo\n\n";
  md += "`" + res["config"].get<std::string>() + "`, seed " +
        std::to_string(res["seed"].get<long>()) +
        ". WFE: " + res["units"]["wfe"].get<std::string>() +
        ", with the Monte-Carlo error of its " +
        "mean; every reconstructor sees the same frames, so differences between them are paired " +
        "and better known than the errors suggest. PSF metrics: " +
        res["units"]["psf"].get<std::string>() + ".\n\n";
  for (const json& c : res["cases"]) {
    const std::string name = c["name"].get<std::string>();
    const bool first = &c == &res["cases"][0];  // its table and PSFs open the page
    md += "### " + name + " (" + std::to_string(c["frames"].get<long>()) + " frames)\n\n" +
          (first ? "" : metrics_table(c) + "\n");
    if (!c.contains("scenario")) continue;  // a combined case has no plots of its own
    if (!first) md += "![long-exposure PSFs, " + name + "](evaluation/psf_" + name + ".png)\n\n";
    md += "![residual variance per mode, " + name + "](evaluation/modes_" + name + ".png)\n\n";
    md += "<details><summary>Residual variance per mode, " + name +
          " (nm<sup>2</sup>)</summary>\n\n" + modes_table(c) + "\n</details>\n\n";
  }
  return md;
}

/// The float-to-hardware difference per case: the cost of quantisation in the PSF's WFE.
std::string quantisation_cost(const json& res) {
  std::string md =
      "| case | carmen (float) WFE (nm) | entry | WFE difference (nm) | frames differing from "
      "carmen_fixed |\n| --- | --- | --- | --- | --- |\n";
  for (const json& c : res["cases"]) {
    if (!c.contains("hardware")) continue;
    for (const auto& [name, h] : c["hardware"].items()) {
      if (!h.contains("wfe_delta_nm")) continue;
      md += "| " + c["name"].get<std::string>() + " | " +
            fmt(c["reconstructors"]["carmen"]["wfe_nm"].get<double>(), 1) + " | " + name + " | " +
            fmt(h["wfe_delta_nm"].get<double>(), 3) + " +- " +
            fmt(h["wfe_delta_err_nm"].get<double>(), 3) + " | " +
            (h.contains("frames_differing_from_carmen_fixed")
                 ? std::to_string(h["frames_differing_from_carmen_fixed"].get<long>())
                 : std::string("-")) +
            " |\n";
    }
  }
  return md;
}

std::string quantised_network(const json& in) {
  if (!in.contains("manifest")) return "";
  const json& m = in["manifest"];
  std::string md = "## The quantised network and its ROM images\n\n";
  md += "`net/`: " + std::to_string(m["images"].size()) +
        " ROM images, each as .mem ($readmemh), " +
        ".coe, .mif and .bin, with `carmen_net.h` for hls/, `carmen_core.vc` (the RTL's " +
        "parameters) and `manifest.json` (formats, checksums, the cycle model's schedule). " +
        std::to_string(m["lanes"].get<int>()) + " lanes; precision `" +
        m["precision_file"].get<std::string>() + "`.\n\n| tensor | format |\n| --- | --- |\n";
  for (const auto& [t, f] : m["formats"].items())
    md += "| " + t + " | `" + f.get<std::string>() + "` |\n";
  if (in.contains("results"))
    md += "\nThe cost of quantisation, paired on the same frames:\n\n" +
          quantisation_cost(in["results"]);
  return md + "\n";
}

int width(const json& formats, const char* tensor) {
  return quant::parse_format(formats[tensor].get<std::string>()).width;
}

/// The synthesised configuration of docs/results/hardware.json with this lane count and the
/// widths the precision file chose (resources do not depend on the weights' values), or null.
const json* synthesised(const json& in) {
  const json& m = in["manifest"];
  for (const json& r : in["synthesis"]["results"]) {
    bool same = r["lanes"] == m["lanes"];
    for (const quant::TensorSpec& t : quant::kTensors)
      if (t.in_precision) same = same && width(r["formats"], t.name) == width(m["formats"], t.name);
    if (same) return &r;
  }
  return nullptr;
}

/// The widths the quantiser derived from the weights (accumulators, biases) where they differ
/// from the synthesised build's: "acc1 27 bits (synthesised: 28)".
std::string derived_differences(const json& m, const json& r) {
  std::string out;
  for (const quant::TensorSpec& t : quant::kTensors)
    if (!t.in_precision && width(r["formats"], t.name) != width(m["formats"], t.name))
      out += std::string(out.empty() ? "" : ", ") + t.name + " " +
             std::to_string(width(m["formats"], t.name)) +
             " bits (synthesised: " + std::to_string(width(r["formats"], t.name)) + ")";
  return out;
}

std::string cycles(const json& in) {
  const json& m = in["manifest"];
  const json& a = m["architecture"];
  const json& s = m["schedule"];
  const long macs = a["inputs"].get<long>() * a["hidden"].get<long>() +
                    a["hidden"].get<long>() * a["outputs"].get<long>();
  std::string md = "### Cycles (the cycle model, carmen_hls/latency.h)\n\n";
  md +=
      "| multiply-accumulates per frame | lanes | latency (cycles) | interval (cycles) | "
      "MAC bound (cycles) |\n| --- | --- | --- | --- | --- |\n| " +
      std::to_string(macs) + " | " + std::to_string(m["lanes"].get<int>()) + " | " +
      std::to_string(s["latency_cycles"].get<long>()) + " | " +
      std::to_string(s["interval_cycles"].get<long>()) + " | " +
      std::to_string(s["mac_bound_cycles"].get<long>()) + " |\n\n";
  const json* r = synthesised(in);
  if (r == nullptr) {
    const double us = s["latency_cycles"].get<double>() / 100.0;
    return md + "No configuration of docs/results/hardware.md was synthesised with these " +
           "lanes and widths; at an assumed 100 MHz the latency is " + fmt(us, 1) + " us.\n\n";
  }
  const bool ice40 = (*r)["target"] == "ice40";
  const double mhz = ice40 ? (*r)["fmax_mhz"].get<double>() : (*r)["clock_mhz"].get<double>();
  const double latency_us = s["latency_cycles"].get<double>() / mhz;
  const double rate = mhz * 1e6 / s["interval_cycles"].get<double>();
  const std::string differ = derived_differences(m, *r);
  md += "Synthesised as `" + (*r)["name"].get<std::string>() +
        "` (docs/results/hardware.md: the same lanes and precision on a random network of this "
        "shape" +
        (differ.empty() ? "" : "; the widths derived from the weights differ: " + differ) + "): ";
  if (ice40) {
    const json& u = (*r)["device_use"];
    auto use = [&](const char* k) {
      return std::to_string(u[k][0].get<long>()) + " / " + std::to_string(u[k][1].get<long>());
    };
    md += "logic cells " + use("ICESTORM_LC") + ", DSP " + use("ICESTORM_DSP") + ", SPRAM " +
          use("ICESTORM_SPRAM") + ", EBR " + use("ICESTORM_RAM") + ", Fmax " + fmt(mhz, 2) +
          " MHz (placed and routed)";
  } else {
    md += "DSP48E1 " + std::to_string((*r)["cells"].value("DSP48E1", 0)) + ", RAMB36E1 " +
          std::to_string((*r)["cells"].value("RAMB36E1", 0)) + ", at an assumed " + fmt(mhz, 0) +
          " MHz (synthesis only)";
  }
  md += ". A reconstruction takes " + fmt(latency_us, 1) + " us, " +
        fmt(100.0 * latency_us * 1e-6 * kCanaryLoopHz, 1) + "% of CANARY's " +
        fmt(1e3 / kCanaryLoopHz, 2) + " ms frame; " + fmt(rate, 0) + " frames/s back to back.\n\n";
  return md;
}

std::string cosim_section(const json& in) {
  if (!in.contains("cosim")) return "";
  const json& c = in["cosim"];
  std::string md = "### Co-simulation (cosim/report.json)\n\n";
  md += std::to_string(c["frames"].get<long>()) + " frames (" + c["source"].get<std::string>() +
        ") through each backend, every Zernike word compared with " +
        (c["reference"] == "fixed" ? "the integer reference (fixed)" : "the vectors file") +
        ".\n\n| backend | mismatching Zernikes | "
        "largest difference (LSB) | simulated frames/s |\n| --- | --- | --- | --- |\n";
  for (const auto& [b, n] : c["mismatches"].items())
    md += "| " + b + " | " + std::to_string(n.get<long>()) + " | " +
          std::to_string(c["max_abs_lsb"][b].get<long>()) + " | " +
          fmt(c["frames_per_second"][b].get<double>(), 0) + " |\n";
  if (c.contains("rtl_cycles_per_frame"))
    md += "\nThe RTL's latency: " + c["rtl_cycles_per_frame"].dump() + " cycles (model " +
          c["model_cycles_per_frame"].dump() + "); interval " +
          (c["rtl_ii_cycles"].is_null() ? std::string("not measured") : c["rtl_ii_cycles"].dump()) +
          " cycles (model " + c["model_ii_cycles"].dump() + ").\n";
  return md + "\n";
}

std::string hardware(const json& in) {
  if (!in.contains("manifest")) return "";
  return "## The hardware\n\n" + cycles(in) + cosim_section(in);
}

/// What the numbers say, in words, from the numbers.
std::string meaning(const json& in) {
  std::string md = "## What the numbers mean\n\n";
  if (in.contains("results"))
    for (const json& c : in["results"]["cases"]) {
      const json& r = c["reconstructors"];
      if (!r.contains("carmen")) continue;
      std::string best;
      for (const char* n : {"ls", "la", "carmen_linear", "carmen"})
        if (r.contains(n) && (best.empty() || r[n]["wfe_nm"] < r[best]["wfe_nm"])) best = n;
      const double wc = r["carmen"]["wfe_nm"].get<double>();
      md += "- " + c["name"].get<std::string>() + ": the best tomographic reconstructor is " +
            best + " (" + fmt(r[best]["wfe_nm"].get<double>(), 1) + " nm).";
      if (r.contains("la"))
        md += " CARMEN's WFE is " + fmt(wc, 1) + " nm, " +
              fmt(std::abs(wc - r["la"]["wfe_nm"].get<double>()), 1) + " nm " +
              (wc > r["la"]["wfe_nm"].get<double>() ? "more" : "less") +
              " than L+A's, which learned on this very atmosphere; CARMEN never saw it.";
      md += "\n";
    }
  if (in.contains("results") && in.contains("manifest"))
    md +=
        "- Quantisation: the hardware's WFE differs from the float network's by the amounts in "
        "the table above, paired on the same frames; a difference within a few times its error "
        "is noise of the Monte-Carlo, not a cost of the hardware.\n";
  if (in.contains("cosim")) {
    const json& c = in["cosim"];
    md += c["passed"].get<bool>()
              ? "- Bit for bit: the RTL and hls/ computed exactly the integer reference's words on "
                "every frame, and the RTL took the cycle model's cycles: carmen_rtl's PSF is the "
                "fixed-point network's, not an approximation of it.\n"
              : "- **The co-simulation failed**: see cosim/report.json for the first mismatch.\n";
  }
  md +=
      "- The paper's experiments at full size: `carmen run --config configs/run/paper.yaml`; "
      "docs/results/paper.md compares our CARMEN with the paper's.\n";
  return md;
}

}  // namespace

/// The first case's table and PSFs: what the page opens with.
std::string headline(const json& in) {
  if (!in.contains("results") || in["results"]["cases"].empty()) return "";
  const json& c = in["results"]["cases"][0];
  const std::string name = c["name"].get<std::string>();
  return "WFE in nm rms over the pupil and the long-exposure PSF's Strehl, FWHM and 50% "
         "encircled-energy diameter on " +
         std::to_string(c["frames"].get<long>()) + " frames of " + name +
         ", every reconstructor on the same frames:\n\n" + metrics_table(c) +
         "\n![long-exposure PSFs, " + name + "](evaluation/psf_" + name + ".png)\n\n";
}

std::string render_run_report(const json& in) {
  return intro(in) + headline(in) + stages_table(in) + evaluation(in) + quantised_network(in) +
         hardware(in) + meaning(in);
}

}  // namespace carmen::host
