#include "carmen/host/simulate.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <vector>

#include "carmen/host/dataset.h"
#include "carmen/host/fits.h"
#include "carmen/host/outputs.h"
#include "carmen/sim/psf.h"
#include "parallel.h"
#include "resources.h"

namespace carmen::host {

namespace {

constexpr long kBlockFrames = 2048;

nlohmann::json dataset_meta(const Scenario& sc, const sim::MoaoSimulator& simulator) {
  nlohmann::json meta;
  meta["format"] = "carmen dataset";
  meta["units"] = {{"slopes", "arcsec"}, {"zernikes", "nm"}};
  meta["slope_order"] =
      "per WFS in asterism order: x slopes of the valid subapertures (row-major from the "
      "lower-left), then y slopes";
  meta["nwfs"] = simulator.nwfs();
  meta["nsa"] = simulator.pupil().nvalid();
  meta["zernike_noll"] = {{"first", 2}, {"last", simulator.config().jmax}};
  nlohmann::json cases = nlohmann::json::array();
  for (std::size_t i = 0; i < sc.cases.size(); ++i)
    cases.push_back({{"name", sc.cases[i].name},
                     {"first_frame", static_cast<long>(i) * sc.frames},
                     {"frames", sc.frames}});
  meta["cases"] = cases;
  meta["seed"] = sc.seed;
  meta["noise"] = sc.sim.wfs.noise;
  meta["screen_size"] = simulator.screen_size();
  meta["scenario"] = to_json(sc);
  meta["config_hash"] = config_hash(sc);
  meta["carmen_version"] = CARMEN_VERSION;
  return meta;
}

/// The FITS of frame 0 into `dir` (built in a staging directory, swapped in whole by the
/// caller after the dataset).
/// The file every --fits directory holds (the last written).
constexpr const char* kFitsMarker = "psf_frame0.fits";

void write_frame0_fits(const Scenario& sc, const sim::MoaoSimulator& simulator,
                       const std::string& dir) {
  sim::Frame frame;
  simulator.simulate(0, sc.seed, 0, frame);
  const double dx = simulator.pupil().dx_m();
  const auto& layers = sc.cases[0].atmosphere.layers;
  for (std::size_t l = 0, used = 0; l < layers.size(); ++l) {
    if (layers[l].fraction <= 0.0) continue;
    // The scaled layer OPD (nm) as the simulator applies it.
    const double scale =
        std::sqrt(layers[l].fraction) * std::pow(sc.cases[0].atmosphere.r0_m, -5.0 / 6.0);
    write_fits(dir + "/screen_layer" + std::to_string(l) + ".fits", frame.screens[used] * scale,
               {{"ALTITUDE", layers[l].altitude_m, "layer altitude [m]"},
                {"FRACTION", layers[l].fraction, "fraction of Cn2"},
                {"PIXSCALE", dx, "sample pitch [m]"},
                {"BUNIT_NM", 1.0, "values are OPD in nm"}});
    ++used;
  }
  write_fits(dir + "/target_opd.fits", frame.target_opd_nm * simulator.pupil().mask(),
             {{"PIXSCALE", dx, "sample pitch [m]"}, {"BUNIT_NM", 1.0, "values are OPD in nm"}});
  const sim::PsfImager imager(simulator.pupil(), sc.psf);
  write_fits(dir + "/" + kFitsMarker, imager.psf(frame.target_opd_nm),
             {{"WAVELEN", sc.psf.wavelength_nm, "wavelength [nm]"},
              {"PIXSCALE", imager.pixel_scale_arcsec(), "pixel scale [arcsec]"},
              {"NORM", 1.0, "peak of the diffraction-limited PSF = 1 (peak = Strehl)"}});
}

}  // namespace

sim::MoaoSimulator make_simulator(const Scenario& sc) {
  std::vector<sim::AtmosphereConfig> cases;
  for (const auto& c : sc.cases) cases.push_back(c.atmosphere);
  return sim::MoaoSimulator(sc.sim, cases);
}

SampleMatrix simulate_samples(const Scenario& sc, long frames_per_case, std::uint64_t seed,
                              int threads) {
  return simulate_samples(sc, frames_per_case, seed, threads,
                          {0, frames_per_case * static_cast<long>(sc.cases.size())});
}

SampleMatrix simulate_samples(const Scenario& sc, long frames_per_case, std::uint64_t seed,
                              int threads, const FrameRange& range) {
  const sim::MoaoSimulator simulator = make_simulator(sc);
  const long total = range.count;
  SampleMatrix m;
  m.slopes.resize(simulator.nslopes(), total);
  m.zernikes.resize(simulator.nmodes(), total);
  m.wfe_nm2.resize(total);
  const int nt = detail::resolve_threads(threads);
  std::vector<sim::Frame> frames(nt);
  detail::parallel_for(total, nt, [&](int t, long k) {
    const long id = range.first + k;
    simulator.simulate(static_cast<std::size_t>(id / frames_per_case), seed,
                       static_cast<std::uint64_t>(id), frames[t]);
    m.slopes.col(k) = frames[t].slopes_arcsec.cast<float>();
    m.zernikes.col(k) = frames[t].zernikes_nm.cast<float>();
    m.wfe_nm2(k) = frames[t].target_wfe_nm2;
  });
  return m;
}

SimulateSummary run_simulate(Scenario sc, const SimulateOptions& opt) {
  check_paths(
      {{"--config", sc.source}},
      {{"--out", opt.out}, {"--fits", opt.fits_dir, OutputPath::Kind::kDirectory, kFitsMarker}});
  if (opt.frames) {
    if (*opt.frames < 1 || *opt.frames > kMaxFrames)
      throw ConfigError("--frames must be in [1, " + std::to_string(kMaxFrames) + "]");
    sc.frames = *opt.frames;
  }
  if (opt.seed) sc.seed = *opt.seed;
  if (opt.noise) {
    sc.sim.wfs.model = sim::WfsModel::kDiffractive;
    sc.sim.wfs.noise = true;
  }
  const sim::MoaoSimulator simulator = make_simulator(sc);

  SimulateSummary sum;
  sum.out = opt.out;
  sum.cases = sc.cases.size();
  sum.total_frames = sc.frames * static_cast<long>(sc.cases.size());
  sum.range = {0, sum.total_frames};
  if (opt.shard) {
    if (!opt.fits_dir.empty())
      throw ConfigError("--fits with --shard: frame 0's FITS come from a run without --shard");
    sum.range = shard_range(*opt.shard, sum.total_frames, "frames");
  }
  sum.frames = sum.range.count;
  sum.screen_size = simulator.screen_size();
  sum.config_hash = config_hash(sc);
  sum.threads = detail::resolve_threads(opt.threads);

  detail::check_disk(
      static_cast<double>(sum.frames) * (simulator.nslopes() + simulator.nmodes()) * sizeof(float),
      opt.out, "--out " + opt.out + ": " + std::to_string(sum.frames) + " frames");
  DatasetHeader header;
  header.frames = sum.frames;
  header.nslopes = simulator.nslopes();
  header.nmodes = simulator.nmodes();
  header.meta = dataset_meta(sc, simulator);
  if (opt.shard)
    header.meta["shard"] =
        to_json(ShardInfo{"simulate", *opt.shard, sum.config_hash, sc.seed, source_revision(),
                          sum.total_frames, sum.range, opt.command});
  DatasetWriter writer(opt.out, header);

  const int ns = simulator.nslopes(), nm = simulator.nmodes();
  const int stride = ns + nm;
  const int nwfs = simulator.nwfs();
  std::vector<float> block(static_cast<std::size_t>(kBlockFrames) * stride);
  // Per-thread accumulators, reduced in thread order (deterministic).
  std::vector<Eigen::VectorXd> slope_ss(sum.threads, Eigen::VectorXd::Zero(nwfs));
  std::vector<double> zern_ss(sum.threads, 0.0), wfe_ss(sum.threads, 0.0);
  std::vector<sim::Frame> frames(sum.threads);
  ProgressBar progress("simulate", "frames", sum.frames, opt.progress);
  const auto t0 = std::chrono::steady_clock::now();

  for (long first = sum.range.first; first < sum.range.end(); first += kBlockFrames) {
    const long count = std::min(kBlockFrames, sum.range.end() - first);
    const int per = ns / nwfs;
    detail::parallel_for(count, sum.threads, [&](int t, long k) {
      sim::Frame& fr = frames[t];
      const long id = first + k;
      simulator.simulate(static_cast<std::size_t>(id / sc.frames), sc.seed,
                         static_cast<std::uint64_t>(id), fr);
      float* row = block.data() + k * stride;
      for (int i = 0; i < ns; ++i) row[i] = static_cast<float>(fr.slopes_arcsec(i));
      for (int i = 0; i < nm; ++i) row[ns + i] = static_cast<float>(fr.zernikes_nm(i));
      for (int w = 0; w < nwfs; ++w)
        slope_ss[t](w) += fr.slopes_arcsec.segment(w * per, per).squaredNorm() / per;
      zern_ss[t] += fr.zernikes_nm.squaredNorm();
      wfe_ss[t] += fr.target_wfe_nm2;
    });
    writer.write(block.data(), count);
    progress.update(first + count - sum.range.first);
  }
  progress.finish();
  std::optional<recon::StagedDirectory> fits;
  if (!opt.fits_dir.empty()) {
    fits.emplace(opt.fits_dir);
    write_frame0_fits(sc, simulator, fits->path().string());
  }
  writer.finish();
  if (fits) fits->commit();
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  Eigen::VectorXd ss = Eigen::VectorXd::Zero(nwfs);
  double zs = 0.0, ws = 0.0;
  for (int t = 0; t < sum.threads; ++t) {
    ss += slope_ss[t];
    zs += zern_ss[t];
    ws += wfe_ss[t];
  }
  sum.wfe_nm = std::sqrt(ws / static_cast<double>(sum.frames));
  const auto& atm0 = sc.cases[0].atmosphere;
  sum.wfe_theory_nm =
      std::sqrt(sim::von_karman_pupil_variance(
          sc.sim.telescope.diameter_m, sc.sim.telescope.obscuration, atm0.r0_m, atm0.L0_m)) *
      sim::kR0WavelengthNm / (2.0 * sim::kPi);
  sum.slope_rms_arcsec = (ss / static_cast<double>(sum.frames)).cwiseSqrt();
  sum.zernike_rms_nm = std::sqrt(zs / static_cast<double>(sum.frames));
  return sum;
}

namespace {

/// A shard dataset's header and its record; ConfigError if it is not a shard.
std::pair<DatasetHeader, ShardInfo> dataset_shard(const std::string& path) {
  const DatasetHeader h = read_dataset_header(path);
  if (!h.meta.contains("shard"))
    throw ConfigError(path + ": shard: missing: a dataset of a run without --shard, not a shard");
  const ShardInfo info = shard_info_from_json(h.meta["shard"], path);
  if (info.kind != "simulate")
    throw ConfigError(path + ": shard.kind is " + info.kind + ", not simulate");
  if (h.frames != info.frames.count)
    throw ConfigError(path + ": frames " + std::to_string(h.frames) + " but shard.frames.count " +
                      std::to_string(info.frames.count));
  return {h, info};
}

}  // namespace

SimulateSummary merge_datasets(const std::vector<std::string>& shards, const std::string& out) {
  std::vector<InputPath> inputs;
  for (const std::string& s : shards) inputs.push_back({"shard", s});
  check_paths(inputs, {{"--out", out}});
  std::vector<DatasetHeader> headers;
  std::vector<std::pair<std::string, ShardInfo>> infos;
  for (const std::string& p : shards) {
    auto [h, info] = dataset_shard(p);
    headers.push_back(std::move(h));
    infos.emplace_back(p, std::move(info));
  }
  const std::vector<std::size_t> order = check_shard_set(infos);
  // The header of the run without --shard: the shard's, less its record, with every frame.
  DatasetHeader header = headers[order.front()];
  header.meta.erase("shard");
  header.frames = infos.front().second.total_frames;
  const auto t0 = std::chrono::steady_clock::now();
  DatasetWriter writer(out, header);
  const int stride = header.nslopes + header.nmodes;
  for (std::size_t k : order) {
    nlohmann::json meta = headers[k].meta;
    meta.erase("shard");
    meta["frames"] = header.meta["frames"];
    if (meta != header.meta)
      throw ConfigError(shards[k] + ": its header differs from " + shards[order.front()] +
                        "'s beyond the shard record");
    const Dataset d = read_dataset(shards[k]);
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows(d.header.frames,
                                                                               stride);
    rows << d.slopes, d.zernikes;
    writer.write(rows.data(), d.header.frames);
  }
  writer.finish();
  SimulateSummary sum;
  sum.out = out;
  sum.frames = sum.total_frames = header.frames;
  sum.range = {0, header.frames};
  sum.config_hash = infos.front().second.config_hash;
  sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

}  // namespace carmen::host
