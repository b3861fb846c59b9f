// Shards: `carmen simulate`, `evaluate` and `qstudy` with `--shard I/N` compute a contiguous
// slice of their frames; `carmen merge` puts N slices together into what one run gives.
//
// Partition: of T frames (per case), shard I of N (1-based) has frames
//   [floor(T (I - 1) / N), floor(T I / N))
// so that the shards are contiguous, in order, differ in size by at most one frame, and cover
// every frame once. A frame is a pure function of the seed and its index (frame-indexed
// seeding), so a shard computes exactly the frames the whole run would.
//
// Every shard records (ShardInfo): its kind, I/N, the hash of everything it was computed from,
// the seed, the source revision of the carmen that ran it, and the frames it covers. merge
// refuses a set that is not the N shards of one run.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace carmen::host {

struct ShardSpec {
  long index = 1;  ///< I, 1-based
  long count = 1;  ///< N
};

/// "I/N" with 1 <= I <= N; ConfigError naming `option` otherwise.
ShardSpec parse_shard(const std::string& text, const std::string& option = "--shard");

struct FrameRange {
  long first = 0, count = 0;
  long end() const { return first + count; }
};

/// Shard spec's frames of `total` (the partition above). ConfigError if N > total (`what`
/// names the frames in the message).
FrameRange shard_range(const ShardSpec& spec, long total, const std::string& what);

/// What every shard records about itself.
struct ShardInfo {
  std::string kind;  ///< simulate, evaluate or qstudy
  ShardSpec spec;
  std::string config_hash;  ///< of everything the shard's numbers depend on
  std::uint64_t seed = 0;
  std::string source_revision;
  long total_frames = 0;  ///< of the whole run (per case)
  FrameRange frames;      ///< this shard's
  std::string command;    ///< the command line that made it
};

nlohmann::json to_json(const ShardInfo& s);
/// From a shard's record; ConfigError naming `file` and the field if it is malformed.
ShardInfo shard_info_from_json(const nlohmann::json& j, const std::string& file);

/// The revision carmen was built from (what shards and results record).
std::string source_revision();

/// FNV-1a hash (16 hex digits) of a file's bytes; ConfigError naming it if it cannot be read.
std::string file_hash(const std::string& path);

/// A set of shards to merge: (file, info). Checks that they are the N shards of one run (the
/// same kind, N, config hash, seed, source revision and frames; each I once; none missing) and
/// returns their positions in shard order. ConfigError naming the file and the field.
std::vector<std::size_t> check_shard_set(
    const std::vector<std::pair<std::string, ShardInfo>>& shards);

/// The file every shard directory holds (written last: the shard is complete).
inline constexpr const char kShardMarker[] = "shard.json";

/// Arrays of numbers beside a shard's JSON record: one binary file, an index of names.
class ShardArrays {
 public:
  void add(const std::string& name, const std::vector<double>& v);
  void add(const std::string& name, const std::vector<float>& v);
  void add(const std::string& name, const std::vector<std::uint64_t>& v);
  const nlohmann::json& index() const { return index_; }
  const std::string& bytes() const { return bytes_; }

 private:
  void add_raw(const std::string& name, const char* type, const void* data, std::size_t n,
               std::size_t size);
  nlohmann::json index_ = nlohmann::json::object();
  std::string bytes_;
};

/// A shard directory (evaluate, qstudy): DIR/shard.json (the record, with the arrays' index)
/// and DIR/shard.bin (the arrays). Written whole or not at all, the record last.
struct ShardDir {
  std::string dir;
  nlohmann::json record;  ///< "shard": the ShardInfo, "arrays": the index, and the payload
  std::string bytes;
  ShardInfo info;
  /// Array `name` of `n` elements; ConfigError naming the file if it is missing or short.
  std::vector<double> f64(const std::string& name, std::size_t n) const;
  std::vector<float> f32(const std::string& name, std::size_t n) const;
  std::vector<std::uint64_t> u64(const std::string& name, std::size_t n) const;
};

/// Returns the record as written.
nlohmann::json write_shard_dir(const std::filesystem::path& dir, nlohmann::json record,
                               const ShardInfo& info, const ShardArrays& arrays);
/// Reads DIR/shard.json and DIR/shard.bin (checked against the record's size and hash).
ShardDir read_shard_dir(const std::string& dir);

}  // namespace carmen::host
