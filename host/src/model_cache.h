// Internal to carmen::host: the hardware models the hls and rtl backends run, each a shared
// library (host/models/model_api.h) compiled for one network: the RTL model for the network's
// formats, shape and lane count (verilated carmen_core; the weights are streamed in through its
// weight-load port at run time), the HLS model for the whole of its carmen_net.h (formats and
// ROM contents). Built by carmen itself from the sources compiled into it, once, and kept in a
// cache directory under a key that hashes everything the model depends on; or taken from a
// prebuilt model directory, which must have been built for the network (checked field by
// field, a ConfigError naming the field otherwise).
#pragma once

#include <memory>
#include <string>

#include "../models/model_api.h"
#include "carmen/quant/manifest.h"

namespace carmen::host::detail {

/// Where models come from.
struct ModelPlace {
  std::string cache_dir;  ///< empty: default_model_cache()
  std::string prebuilt;   ///< a model directory to use instead (never built)
  bool progress = true;   ///< a line on stderr when a model is built or waited for
};

/// $CARMEN_MODEL_CACHE, else $XDG_CACHE_HOME/carmen/models, else ~/.cache/carmen/models.
std::string default_model_cache();

/// A model library, open while any user holds it.
class ModelLibrary {
 public:
  explicit ModelLibrary(const std::string& dir);
  ~ModelLibrary();
  ModelLibrary(const ModelLibrary&) = delete;
  ModelLibrary& operator=(const ModelLibrary&) = delete;
  const std::string& dir() const { return dir_; }
  const carmen_rtl_model* rtl() const;  ///< its table (throws when it is no RTL model)
  const carmen_hls_model* hls() const;

 private:
  const void* table(const char* symbol) const;
  void* handle_ = nullptr;
  std::string dir_;
};

/// The RTL model of a network (`net_dir` names it in messages), verilated as the benches
/// verilate the core (assertions on, FST tracing compiled in). weight_ram: a
/// quant::WeightRam code.
std::shared_ptr<ModelLibrary> rtl_model(const quant::LaidOutNetwork& net,
                                        const std::string& net_dir, int weight_ram,
                                        const ModelPlace& place);

/// The HLS model of a network.
std::shared_ptr<ModelLibrary> hls_model(const quant::LaidOutNetwork& net,
                                        const std::string& net_dir, const ModelPlace& place);

}  // namespace carmen::host::detail
