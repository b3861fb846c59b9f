// The dataset file: frames of (slopes, true on-axis Zernikes) with a self-describing header.
//
// Layout (little-endian), version 1:
//   bytes 0-7    magic "CARMENDS"
//   bytes 8-11   uint32 format version (1)
//   bytes 12-15  uint32 0 (reserved)
//   bytes 16-23  uint64 length L of the JSON header
//   bytes 24..   L bytes of JSON: frames, nslopes, nmodes, units, slope order, cases (name,
//                first frame, frame count), seed, noise, the resolved scenario and its hash
//   then         frames x (nslopes + nmodes) float32: per frame the slope vector (arcsec, the
//                order of carmen/sim/shwfs.h) followed by Zernike modes 2..28 (nm)
// The header holds everything needed to re-create the file (`carmen simulate` with the stored
// scenario, seed and frames gives the same bytes).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "carmen/recon/atomic_file.h"

namespace carmen::host {

constexpr char kDatasetMagic[8] = {'C', 'A', 'R', 'M', 'E', 'N', 'D', 'S'};
constexpr std::uint32_t kDatasetVersion = 1;

/// A user error in a dataset file (wrong magic, truncated, NaN...). Names the file.
class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DatasetHeader {
  long frames = 0;
  int nslopes = 0;
  int nmodes = 0;
  nlohmann::json meta;  ///< everything else (cases, scenario, units...), stored verbatim
};

/// Writes a dataset atomically: frames go to a temporary file of its own beside `path`
/// (recon::TempFile), renamed to `path` by finish(). If finish() is never reached (an error,
/// an exception, a signal) the temporary is removed, so a failed run leaves no output behind.
class DatasetWriter {
 public:
  DatasetWriter(const std::string& path, const DatasetHeader& header);
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  /// Appends frames: `block` is frames x (nslopes + nmodes), row-major.
  void write(const float* block, long nframes);
  void finish();

 private:
  std::string path_;
  recon::TempFile file_;
  DatasetHeader header_;
  std::ofstream out_;
  long written_ = 0;
};

/// A dataset in memory. Slopes and Zernikes are frames x n, row-major (one frame per row).
struct Dataset {
  DatasetHeader header;
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> slopes;
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> zernikes;
};

/// Reads and checks a dataset: magic, version, header fields, exact file size, finite values.
/// Throws DatasetError naming the file and what is wrong.
Dataset read_dataset(const std::string& path);
DatasetHeader read_dataset_header(const std::string& path);

}  // namespace carmen::host
