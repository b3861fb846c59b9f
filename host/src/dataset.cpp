#include "carmen/host/dataset.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "carmen/host/config.h"
#include "carmen/recon/input_file.h"

namespace carmen::host {

namespace {

constexpr std::size_t kFixedHeaderBytes = 24;

template <class T>
void put(std::ostream& out, T v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof v);
}

template <class T>
bool get(std::istream& in, T& v) {
  return static_cast<bool>(in.read(reinterpret_cast<char*>(&v), sizeof v));
}

/// A header count: a JSON integer in [lo, hi] (no 200.7, no 2^62).
long header_count(const nlohmann::json& meta, const char* key, long lo, long hi,
                  const std::string& path) {
  const auto it = meta.find(key);
  if (it == meta.end()) throw DatasetError(path + ": bad header: " + key + " is missing");
  if (!it->is_number_integer() || it->get<long long>() < lo || it->get<long long>() > hi ||
      (it->is_number_unsigned() &&
       it->get<unsigned long long>() > static_cast<unsigned long long>(hi)))
    throw DatasetError(path + ": bad header: " + key + " must be an integer in [" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "], got " + it->dump());
  return it->get<long>();
}

/// The header describes what its scenario makes: the stored config hash is the scenario's (an
/// edited scenario or body is caught) and the frame shape is the scenario's geometry (a header
/// with slopes and modes swapped is caught).
void check_header_scenario(const DatasetHeader& h, const std::string& path) {
  const auto scenario = h.meta.find("scenario");
  const auto hash = h.meta.find("config_hash");
  if (scenario == h.meta.end() || hash == h.meta.end() || !hash->is_string())
    throw DatasetError(path + ": bad header: scenario and config_hash are missing");
  if (fnv1a_hex(scenario->dump()) != hash->get<std::string>())
    throw DatasetError(path + ": bad header: config_hash " + hash->get<std::string>() +
                       " is not its scenario's (" + fnv1a_hex(scenario->dump()) +
                       "): the header was edited");
  Scenario sc;
  try {
    sc = load_scenario_text(scenario->dump(), path + ": header scenario", ".");
  } catch (const ConfigError& e) {
    throw DatasetError(std::string("bad header: ") + e.what());
  }
  const int nslopes = scenario_slopes(sc);
  const int nmodes = sc.sim.jmax - 1;
  if (h.nslopes != nslopes || h.nmodes != nmodes)
    throw DatasetError(path + ": bad header: nslopes " + std::to_string(h.nslopes) +
                       " and nmodes " + std::to_string(h.nmodes) + ", but its scenario makes " +
                       std::to_string(nslopes) + " slopes and " + std::to_string(nmodes) +
                       " modes a frame");
}

struct Opened {
  std::ifstream in;
  DatasetHeader header;
  std::uint64_t data_offset = 0;
};

Opened open_dataset(const std::string& path) {
  Opened o;
  try {
    recon::check_input_file(path);
  } catch (const recon::InputFileError& e) {
    throw DatasetError(e.what());
  }
  o.in.open(path, std::ios::binary);
  if (!o.in) throw DatasetError(path + ": cannot open the dataset");
  char magic[8];
  if (!o.in.read(magic, 8) || std::memcmp(magic, kDatasetMagic, 8) != 0)
    throw DatasetError(path + ": not a carmen dataset (bad magic)");
  std::uint32_t version = 0, reserved = 0;
  std::uint64_t json_len = 0;
  if (!get(o.in, version) || !get(o.in, reserved) || !get(o.in, json_len))
    throw DatasetError(path + ": truncated header");
  if (version != kDatasetVersion)
    throw DatasetError(path + ": format version " + std::to_string(version) +
                       " is not supported (this carmen reads version " +
                       std::to_string(kDatasetVersion) + ")");
  const auto file_size = std::filesystem::file_size(path);
  if (json_len > file_size) throw DatasetError(path + ": truncated header");
  std::string text(json_len, '\0');
  if (!o.in.read(text.data(), static_cast<std::streamsize>(json_len)))
    throw DatasetError(path + ": truncated header");
  try {
    o.header.meta = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw DatasetError(path + ": bad header: " + e.what());
  }
  if (!o.header.meta.is_object()) throw DatasetError(path + ": bad header: not a JSON object");
  o.header.frames = header_count(o.header.meta, "frames", 0, kMaxDatasetFrames, path);
  o.header.nslopes = static_cast<int>(header_count(o.header.meta, "nslopes", 1, kMaxSlopes, path));
  o.header.nmodes = static_cast<int>(header_count(o.header.meta, "nmodes", 1, kMaxModes, path));
  check_header_scenario(o.header, path);
  // Within those limits the size below cannot overflow 64 bits.
  o.data_offset = kFixedHeaderBytes + json_len;
  const std::uint64_t expected =
      o.data_offset + static_cast<std::uint64_t>(o.header.frames) *
                          static_cast<std::uint64_t>(o.header.nslopes + o.header.nmodes) * 4u;
  if (file_size != expected)
    throw DatasetError(path + ": size " + std::to_string(file_size) + " bytes, the header says " +
                       std::to_string(expected) + " (" + std::to_string(o.header.frames) +
                       " frames): the file is truncated or corrupt");
  return o;
}

}  // namespace

DatasetWriter::DatasetWriter(const std::string& path, const DatasetHeader& header)
    : path_(path), file_(path), header_(header) {
  out_.open(file_.temp(), std::ios::binary | std::ios::trunc);
  if (!out_) throw DatasetError(path + ": cannot create the output file");
  nlohmann::json meta = header.meta;
  meta["frames"] = header.frames;
  meta["nslopes"] = header.nslopes;
  meta["nmodes"] = header.nmodes;
  const std::string text = meta.dump(1);
  out_.write(kDatasetMagic, 8);
  put<std::uint32_t>(out_, kDatasetVersion);
  put<std::uint32_t>(out_, 0);
  put<std::uint64_t>(out_, text.size());
  out_.write(text.data(), static_cast<std::streamsize>(text.size()));
}

DatasetWriter::~DatasetWriter() = default;

void DatasetWriter::write(const float* block, long nframes) {
  const std::size_t n = static_cast<std::size_t>(nframes) * (header_.nslopes + header_.nmodes);
  out_.write(reinterpret_cast<const char*>(block), static_cast<std::streamsize>(n * sizeof(float)));
  if (!out_) throw DatasetError(path_ + ": write failed (disk full?)");
  written_ += nframes;
}

void DatasetWriter::finish() {
  if (written_ != header_.frames)
    throw DatasetError(path_ + ": wrote " + std::to_string(written_) + " frames, header says " +
                       std::to_string(header_.frames));
  out_.close();
  if (!out_) throw DatasetError(path_ + ": write failed");
  file_.commit();
}

DatasetHeader read_dataset_header(const std::string& path) { return open_dataset(path).header; }

Dataset read_dataset(const std::string& path) {
  Opened o = open_dataset(path);
  Dataset d;
  d.header = o.header;
  const long nf = o.header.frames;
  const int ns = o.header.nslopes, nm = o.header.nmodes;
  d.slopes.resize(nf, ns);
  d.zernikes.resize(nf, nm);
  std::vector<float> row(static_cast<std::size_t>(ns + nm));
  for (long f = 0; f < nf; ++f) {
    if (!o.in.read(reinterpret_cast<char*>(row.data()),
                   static_cast<std::streamsize>(row.size() * sizeof(float))))
      throw DatasetError(path + ": truncated at frame " + std::to_string(f));
    for (int i = 0; i < ns + nm; ++i)
      if (!std::isfinite(row[i]))
        throw DatasetError(path + ": frame " + std::to_string(f) + " has a non-finite " +
                           (i < ns ? "slope (index " + std::to_string(i) + ")"
                                   : "Zernike (mode index " + std::to_string(i - ns) + ")"));
    d.slopes.row(f) = Eigen::Map<const Eigen::RowVectorXf>(row.data(), ns);
    d.zernikes.row(f) = Eigen::Map<const Eigen::RowVectorXf>(row.data() + ns, nm);
  }
  return d;
}

}  // namespace carmen::host
