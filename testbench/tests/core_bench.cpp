#include "core_bench.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace carmen::testbench {

double Rng::normal() {
  double u1 = uniform();
  while (u1 <= 0.0) u1 = uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

Eigen::MatrixXf bench_slopes(long frames, std::uint64_t seed) {
  Rng rng(seed);
  Eigen::MatrixXf x(216, frames);
  for (long f = 0; f < frames; ++f) {
    for (int i = 0; i < 216; ++i) {
      double v;
      if (f < 100) {
        v = 0.02 * rng.normal();  // mild: nothing saturates
      } else if (f == 100) {
        v = 1e3;  // every slope at the input's maximum
      } else if (f == 101) {
        v = -1e3;  // ... minimum
      } else if (f == 102) {
        v = 0.0;
      } else if (f == 103) {
        v = (i % 2) ? 1e3 : -1e3;
      } else {
        v = 0.3 * rng.normal() * (f % 10 == 9 ? 20.0 : 1.0);
      }
      x(i, f) = static_cast<float>(v);
    }
  }
  return x;
}

std::vector<std::uint64_t> load_words(const std::string& dir, int lanes) {
  const std::string path = dir + "/manifest.json";
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the manifest");
  const nlohmann::json m = nlohmann::json::parse(in);
  std::vector<std::string> order;
  for (int l = 0; l < lanes; ++l) order.push_back("w1_lane" + std::to_string(l));
  order.push_back("b1");
  if (m.at("sigmoid").at("entries").get<int>() > 0) order.push_back("sigmoid");
  for (int l = 0; l < lanes; ++l) order.push_back("w2_lane" + std::to_string(l));
  order.push_back("b2");
  const auto& images = m.at("images");
  if (images.size() != order.size())
    throw std::runtime_error(path + ": " + std::to_string(images.size()) +
                             " images, the core loads " + std::to_string(order.size()));
  std::vector<std::uint64_t> words;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto& img = images[k];
    const std::string name = img.at("name").get<std::string>();
    if (name != order[k])
      throw std::runtime_error(path + ": image " + std::to_string(k) + " is \"" + name +
                               "\", the core loads " + order[k] + " there");
    const int width = img.at("width");
    const quant::RomImage rom =
        quant::read_rom(dir + "/" + img.at("files").at("mem").at("file").get<std::string>(),
                        quant::RomFormat::kMem, width, img.at("depth"), false);
    for (std::int64_t w : rom.words) words.push_back(static_cast<std::uint64_t>(w));
  }
  return words;
}

}  // namespace carmen::testbench
