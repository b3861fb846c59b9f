#include "model_cache.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

#include "carmen/host/config.h"
#include "carmen/quant/artefacts.h"
#include "carmen/quant/rom.h"
#include "carmen/recon/atomic_file.h"
#include "embedded_files.h"
#include "process.h"

namespace carmen::host::detail {

namespace fs = std::filesystem;

namespace {

constexpr char kLibrary[] = "model.so";
constexpr char kDescription[] = "model.json";
/// What the models are compiled and linked with besides their own flags: carmen's sanitizers in
/// a CARMEN_SANITIZE build (CARMEN_SANITIZE_FLAGS of the top CMakeLists.txt), else nothing. Part
/// of the models' keys: a sanitized model loads only into a sanitized carmen.
constexpr char kModelFlags[] = CARMEN_MODEL_FLAGS;
/// What Verilator's code in an RTL model is compiled with besides the optimisation level: its
/// runtime (OPT_GLOBAL) and the C++ it generates (OPT_FAST, OPT_SLOW). Nothing, or in a
/// CARMEN_SANITIZE build CARMEN_VERILATOR_RUNTIME_FLAGS and CARMEN_VERILATED_FLAGS of the top
/// CMakeLists.txt.
constexpr char kVerilatorRuntimeFlags[] = CARMEN_VERILATOR_RUNTIME_FLAGS;
constexpr char kVerilatedFlags[] = CARMEN_VERILATED_FLAGS;

/// Those flags with the optimisation levels, as Verilator's -MAKEFLAGS (it runs make through the
/// shell: the quotes keep each variable's flags one value). Part of the RTL models' keys.
std::string verilated_make_flags() {
  const std::string g = kVerilatedFlags;
  return "OPT_FAST='-O2 " + g + "' OPT_SLOW='-O1 " + g + "' OPT_GLOBAL='-O2 " +
         kVerilatorRuntimeFlags + "'";
}

/// kModelFlags as arguments.
std::vector<std::string> model_flags() {
  std::vector<std::string> flags;
  std::istringstream in(kModelFlags);
  for (std::string f; in >> f;) flags.push_back(f);
  return flags;
}

void note(bool progress, const std::string& msg) {
  if (progress) std::fprintf(stderr, "carmen: %s\n", msg.c_str());
}

/// A C++ raw string literal of generated text (which never holds the delimiter).
std::string raw_literal(const std::string& text) {
  return "R\"carmen_model(" + text + ")carmen_model\"";
}

/// An exclusive lock on a file, held while the object lives.
class FileLock {
 public:
  FileLock(const fs::path& path, bool progress, const std::string& what) {
    fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error(path.string() + ": cannot create the lock file");
    if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      note(progress, "waiting for another carmen building the " + what + " model");
      flock(fd_, LOCK_EX);
    }
  }
  ~FileLock() { close(fd_); }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

/// What a model build is given: its private directory, where it will be once complete, and the
/// log its tools write (beside the directory, so that a failed build's log stays).
struct BuildPlace {
  fs::path dir, final_dir, log;
};

/// The cache's model `name` (a directory holding model.so): built by `build` into a private
/// directory that is renamed into place when complete, under a lock so that concurrent carmens
/// build it once. The log moves into the model's directory (build.log) when the build succeeds
/// and stays at <cache>/<name>.log when it fails.
/// Verilator's makefiles split paths at blanks and expand make's own characters: a cache
/// whose path holds one cannot build a model (a ConfigError naming it, before any work).
void check_buildable(const fs::path& root) {
  const std::string path = root.string();
  const std::size_t bad = path.find_first_of(" \t\n#$%:;*?[]\"'\\");
  if (bad != std::string::npos)
    throw ConfigError("model cache " + path + ": make cannot build in a path holding '" +
                      path[bad] + "'; give --model-cache (or CARMEN_MODEL_CACHE) another place");
}

fs::path cached_model(const ModelPlace& place, const std::string& name, const std::string& what,
                      const std::function<void(const BuildPlace&)>& build) {
  const fs::path root = place.cache_dir.empty() ? default_model_cache() : place.cache_dir;
  const fs::path final_dir = fs::absolute(root / name);
  if (fs::exists(final_dir / kLibrary)) return final_dir;
  check_buildable(fs::absolute(root));
  fs::create_directories(root);
  FileLock lock(root / (name + ".lock"), place.progress, what);
  if (fs::exists(final_dir / kLibrary)) return final_dir;
  const BuildPlace b{fs::absolute(root / (name + ".build-" + std::to_string(getpid()))), final_dir,
                     fs::absolute(root / (name + ".log"))};
  fs::remove_all(b.dir);
  fs::remove(b.log);
  fs::create_directories(b.dir);
  note(place.progress, "building the " + what + " model (once; kept in " + final_dir.string() +
                           ")");
  const auto t0 = std::chrono::steady_clock::now();
  try {
    build(b);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(b.dir, ec);
    throw;
  }
  fs::rename(b.log, b.dir / "build.log");
  fs::remove_all(final_dir);
  fs::rename(b.dir, final_dir);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  note(place.progress, "built the " + what + " model in " + std::to_string(static_cast<int>(s + 0.5)) +
                           " s");
  return final_dir;
}

/// Runs a build tool into the build log; throws naming the log when it fails.
void run_tool(const std::vector<std::string>& argv, const fs::path& log, const std::string& what) {
  {
    std::ofstream l(log, std::ios::app);
    for (const std::string& a : argv) l << a << ' ';
    l << "\n";
  }
  const int status = run_process(argv, log.string());
  if (status == 127)
    throw std::runtime_error(argv[0] + " not found: the " + what +
                             " model needs it (scripts/setup.sh installs it), or pass a prebuilt "
                             "model");
  if (status != 0)
    throw std::runtime_error("building the " + what + " model failed (" + argv[0] + " exit " +
                             std::to_string(status) + "); see " + log.string());
}

std::string key_of(const std::string& text) { return quant::sha256(text).substr(0, 16); }

/// What the RTL model is verilated with: every parameter but the image files, which only
/// initialise memories that the weight-load port fills at run time.
std::string rtl_parameter_text(const quant::LaidOutNetwork& net) {
  std::vector<quant::RtlParameter> p;
  for (const quant::RtlParameter& r : quant::rtl_parameters(net.q, net.lanes, ""))
    if (r.kind != quant::RtlParameter::Kind::kString) p.push_back(r);
  return quant::verilator_parameter_file(p, {});
}

/// The RTL sources in compilation order: rtl/files.f's, then the SPRAM primitive's model.
std::vector<std::string> rtl_sources(const fs::path& src) {
  std::vector<std::string> files;
  std::istringstream f(embedded_file("rtl/files.f"));
  for (std::string line; std::getline(f, line);)
    if (line.size() > 3 && line.compare(line.size() - 3, 3, ".sv") == 0)
      files.push_back((src / "rtl" / line).string());
  files.push_back((src / "sv" / "SB_SPRAM256KA.sv").string());
  return files;
}

/// Zero images of every memory's depth, for the banks' $readmemh (the load port fills them).
void write_zero_images(const quant::LaidOutNetwork& net, const fs::path& dir) {
  fs::create_directories(dir);
  for (const quant::Image& img : quant::images(net.q, net.lanes)) {
    quant::RomImage rom;
    rom.width = quant::format(net.q, img.tensor).width;
    rom.words.assign(static_cast<std::size_t>(img.words.size()), 0);
    quant::write_rom((dir / (img.name + ".mem")).string(), quant::RomFormat::kMem, rom, {});
  }
}

void build_rtl(const quant::LaidOutNetwork& net, const std::string& parameters, int weight_ram,
               const BuildPlace& place) {
  const fs::path& build = place.dir;
  const fs::path src = build / "src";
  write_embedded("rtl/", src / "rtl");
  write_embedded("testbench/sv/", src / "sv");
  write_embedded("testbench/include/", src / "include");
  write_embedded("host/models/", src);
  recon::write_file_atomically(src / "model_build.h",
                               "// Written by carmen's model builder.\n#pragma once\n"
                               "static const char kModelParameters[] = " +
                                   raw_literal(parameters) +
                                   ";\nstatic const int kModelWeightRam = " +
                                   std::to_string(weight_ram) + ";\n");
  write_zero_images(net, build / "img");
  // The images as they will be named once the build directory is renamed into place.
  recon::write_file_atomically(
      build / "params.vc",
      quant::verilator_parameter_file(
          quant::rtl_parameters(net.q, net.lanes, (place.final_dir / "img").string()), {}));
  // As the benches verilate the core: assertions on, FST tracing compiled in (written only when
  // a waveform is asked for).
  std::vector<std::string> argv = {
      "verilator",
      "--cc",
      "--exe",
      "--build",
      "-j",
      std::to_string(std::max(1u, std::thread::hardware_concurrency())),
      "-O3",
      "--x-assign",
      "fast",
      "--x-initial",
      "fast",
      "--assert",
      "--trace-fst",
      "--output-split",
      "0",
      "-I" + (src / "rtl").string(),
      "-Mdir",
      (build / "obj").string(),
      "--top-module",
      "carmen_core",
      "--prefix",
      "Vcarmen_core",
      "-f",
      (build / "params.vc").string(),
      "-GWeightRam=" + std::to_string(weight_ram),
      "-CFLAGS",
      "-fPIC -std=c++17 -I" + src.string() + " -I" + (src / "include").string(),
      "-LDFLAGS",
      "-shared -Wl,-Bsymbolic",
      "-MAKEFLAGS",
      verilated_make_flags(),
      "-o",
      kLibrary};
  // The sanitizers of a CARMEN_SANITIZE build (Verilator appends every -CFLAGS and -LDFLAGS).
  for (const std::string& f : model_flags()) argv.insert(argv.end(), {"-CFLAGS", f, "-LDFLAGS", f});
  for (const std::string& f : rtl_sources(src)) argv.push_back(f);
  argv.push_back((src / "rtl_model.cpp").string());
  run_tool(argv, place.log, "RTL");
  fs::rename(build / "obj" / kLibrary, build / kLibrary);
  fs::remove_all(build / "obj");  // the generated C++ and its objects: megabytes, not needed
}

void build_hls(const std::string& config, const BuildPlace& place) {
  const fs::path src = place.dir / "src";
  write_embedded("hls/include/", src / "include");
  write_embedded("hls/src/", src);
  write_embedded("host/models/", src);
  recon::write_file_atomically(src / "carmen_net.h", config);
  recon::write_file_atomically(src / "model_build.h",
                               "// Written by carmen's model builder.\n#pragma once\n"
                               "static const char kModelConfig[] = " +
                                   raw_literal(config) + ";\n");
  std::vector<std::string> argv = model_flags();
  argv.insert(argv.begin(), {"c++", "-std=c++14", "-O2", "-fPIC", "-shared", "-Wl,-Bsymbolic"});
  argv.insert(argv.end(), {"-I" + src.string(), "-I" + (src / "include").string(),
                           (src / "carmen_top.cpp").string(), (src / "hls_model.cpp").string(),
                           "-o", (place.dir / kLibrary).string()});
  run_tool(argv, place.log, "HLS");
}

/// The first line where a model's record and the network's differ, or -1.
long first_difference(const std::string& a, const std::string& b, std::string* line_a,
                      std::string* line_b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  for (long n = 0;; ++n) {
    const bool ga = static_cast<bool>(std::getline(sa, la));
    const bool gb = static_cast<bool>(std::getline(sb, lb));
    if (!ga && !gb) return -1;
    if (!ga || !gb || la != lb) {
      *line_a = ga ? la : "(nothing)";
      *line_b = gb ? lb : "(nothing)";
      return n;
    }
  }
}

/// Refuses an RTL model built for other parameters, naming the contract field.
void check_rtl_model(const ModelLibrary& lib, const quant::LaidOutNetwork& net,
                     const std::string& net_dir, const std::string& parameters,
                     int weight_ram) {
  const carmen_rtl_model* t = lib.rtl();
  std::string got, want;
  if (first_difference(t->parameters, parameters, &got, &want) >= 0) {
    std::string field = "parameters";
    for (const quant::RtlParameter& r : quant::rtl_parameters(net.q, net.lanes, ""))
      if (want.rfind("-G" + r.name + "=", 0) == 0 || got.rfind("-G" + r.name + "=", 0) == 0)
        field = r.field;
    throw ConfigError(net_dir + "/" + quant::kManifestFile + ": " + field + ": the RTL model " +
                      lib.dir() + " was built for " + got + ", this network needs " + want);
  }
  if (t->weight_ram != weight_ram)
    throw ConfigError(lib.dir() + ": built with WeightRam " + std::to_string(t->weight_ram) +
                      ", " + std::to_string(weight_ram) + " asked for");
}

/// The field of the network a line of carmen_net.h comes from: a format's typedef, a size or
/// code of the enum ("    lanes = 4,"), or the ROM arrays.
std::string hls_config_field(const std::string& line) {
  for (const quant::TensorSpec& s : quant::kTensors)
    if (line.find("typedef") != std::string::npos &&
        line.find(std::string(" ") + s.hls_type + ";") != std::string::npos)
      return std::string("formats.") + s.name;
  const std::size_t eq = line.find(" = ");
  if (eq != std::string::npos && line.find("static") == std::string::npos) {
    const std::size_t start = line.find_first_not_of(' ');
    return "carmen_net::" + line.substr(start, eq - start);
  }
  return "the images (ROM contents)";
}

/// Refuses an HLS model compiled for another network, naming the field.
void check_hls_model(const ModelLibrary& lib, const std::string& net_dir,
                     const std::string& config) {
  std::string got, want;
  if (first_difference(lib.hls()->config, config, &got, &want) < 0) return;
  const std::string field = hls_config_field(want);
  throw ConfigError(net_dir + "/" + quant::kManifestFile + ": " + field + ": the HLS model " +
                    lib.dir() + " was compiled with '" + got + "', this network needs '" + want +
                    "'");
}

std::string tool_identity(const char* tool) { return first_output_line({tool, "--version"}); }

/// model.json: for people looking into the cache (the library carries what it was built for).
void describe(const fs::path& dir, const char* kind, const std::string& net_dir,
              const std::string& key) {
  const nlohmann::json d = {{"kind", kind},
                            {"key", key},
                            {"first_built_for", net_dir},
                            {"sources", std::string(kModelSourcesHash)},
                            {"carmen", CARMEN_VERSION " " CARMEN_SOURCE_REVISION}};
  recon::write_file_atomically(dir / kDescription, d.dump(1) + "\n");
}

}  // namespace

std::string default_model_cache() {
  if (const char* c = std::getenv("CARMEN_MODEL_CACHE"); c != nullptr && *c != '\0') return c;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x != nullptr && *x != '\0')
    return (fs::path(x) / "carmen" / "models").string();
  const char* home = std::getenv("HOME");
  return (fs::path(home != nullptr ? home : "/tmp") / ".cache" / "carmen" / "models").string();
}

ModelLibrary::ModelLibrary(const std::string& dir) : dir_(dir) {
  const std::string so = (fs::path(dir) / kLibrary).string();
  if (!fs::exists(so)) throw ConfigError(dir + ": no " + kLibrary + ": not a carmen model directory");
  handle_ = dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle_ == nullptr) throw std::runtime_error(so + ": cannot be loaded: " + dlerror());
}

ModelLibrary::~ModelLibrary() {
  if (handle_ != nullptr) dlclose(handle_);
}

const void* ModelLibrary::table(const char* symbol) const {
  void* f = dlsym(handle_, symbol);
  if (f == nullptr) throw ConfigError(dir_ + ": not a model of this kind (no " + symbol + ")");
  using TableFn = const void* (*)();
  const void* t = reinterpret_cast<TableFn>(f)();
  // Both tables start with their ABI version.
  if (*static_cast<const int*>(t) != CARMEN_MODEL_ABI)
    throw ConfigError(dir_ + ": built for model interface " +
                      std::to_string(*static_cast<const int*>(t)) + ", this carmen speaks " +
                      std::to_string(CARMEN_MODEL_ABI) + ": rebuild it");
  return t;
}

const carmen_rtl_model* ModelLibrary::rtl() const {
  return static_cast<const carmen_rtl_model*>(table("carmen_rtl_model_table"));
}

const carmen_hls_model* ModelLibrary::hls() const {
  return static_cast<const carmen_hls_model*>(table("carmen_hls_model_table"));
}

std::shared_ptr<ModelLibrary> rtl_model(const quant::LaidOutNetwork& net,
                                        const std::string& net_dir, int weight_ram,
                                        const ModelPlace& place) {
  const std::string parameters = rtl_parameter_text(net);
  fs::path dir = place.prebuilt;
  if (dir.empty()) {
    const std::string key =
        key_of(std::string("rtl\n") + kModelSourcesHash + "\n" + tool_identity("verilator") + "\n" +
               parameters + std::to_string(weight_ram) + kModelFlags + verilated_make_flags());
    dir = cached_model(place, "rtl-" + key, "RTL", [&](const BuildPlace& b) {
      build_rtl(net, parameters, weight_ram, b);
      describe(b.dir, "rtl", net_dir, key);
    });
  }
  auto lib = std::make_shared<ModelLibrary>(dir.string());
  check_rtl_model(*lib, net, net_dir, parameters, weight_ram);
  return lib;
}

std::shared_ptr<ModelLibrary> hls_model(const quant::LaidOutNetwork& net,
                                        const std::string& net_dir, const ModelPlace& place) {
  const std::string config = quant::hls_config_header(net.q, net.lanes, {});
  fs::path dir = place.prebuilt;
  if (dir.empty()) {
    const std::string key = key_of(std::string("hls\n") + kModelSourcesHash + "\n" +
                                   tool_identity("c++") + "\n" + config + kModelFlags);
    dir = cached_model(place, "hls-" + key, "HLS", [&](const BuildPlace& b) {
      build_hls(config, b);
      describe(b.dir, "hls", net_dir, key);
    });
  }
  auto lib = std::make_shared<ModelLibrary>(dir.string());
  check_hls_model(*lib, net_dir, config);
  return lib;
}

}  // namespace carmen::host::detail
