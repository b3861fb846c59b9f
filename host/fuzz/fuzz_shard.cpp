// Shard directories (carmen merge): the input is shard.json, a NUL byte, then shard.bin (JSON
// text holds no raw NUL); read_shard_dir, then every array of the record's index read back as
// merge reads it: as the type merge expects (the index's own, f64 when it names none) with the
// element count a configuration would ask for (the index's own, up to 2^20).
#include <cstring>

#include "carmen/host/config.h"
#include "carmen/host/shard.h"
#include "fuzz.h"

namespace {

void read_arrays(const carmen::host::ShardDir& d) {
  const nlohmann::json& index = d.record.at("arrays");
  if (!index.is_object()) return;
  for (const auto& [name, a] : index.items()) {
    const nlohmann::json* count = a.is_object() && a.contains("count") ? &a["count"] : nullptr;
    if (count == nullptr || !count->is_number_unsigned() || *count > (1u << 20)) continue;
    const std::size_t n = count->get<std::size_t>();
    const std::string type = a.contains("type") && a["type"].is_string()
                                 ? a["type"].get<std::string>()
                                 : std::string("f64");
    if (type == "f32")
      d.f32(name, n);
    else if (type == "u64")
      d.u64(name, n);
    else
      d.f64(name, n);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace carmen;
  const auto* nul = static_cast<const std::uint8_t*>(std::memchr(data, 0, size));
  const std::size_t json_size = nul != nullptr ? static_cast<std::size_t>(nul - data) : size;
  const auto dir = fuzz::scratch_dir() / "shard";
  std::filesystem::create_directories(dir);
  fuzz::write_file(dir / "shard.json", data, json_size);
  fuzz::write_file(dir / "shard.bin", nul != nullptr ? nul + 1 : data + size,
                   nul != nullptr ? size - json_size - 1 : 0);
  fuzz::expect_bad_input_only([&] { read_arrays(host::read_shard_dir(dir.string())); });
  return 0;
}
