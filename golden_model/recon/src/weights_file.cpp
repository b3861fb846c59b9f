#include "carmen/recon/weights_file.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include "carmen/recon/atomic_file.h"
#include "carmen/recon/input_file.h"

namespace carmen::recon {

namespace {

using nlohmann::json;

json vec(const Eigen::Ref<const VectorXf>& v) {
  return json(std::vector<float>(v.data(), v.data() + v.size()));
}

json mat(const MatrixXf& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) rows.push_back(vec(m.row(i).transpose()));
  return rows;
}

class Reader {
 public:
  Reader(const json& root, std::string path) : root_(root), path_(std::move(path)) {}
  [[noreturn]] void fail(const std::string& field, const std::string& msg) const {
    throw WeightsError(path_ + ": " + field + ": " + msg);
  }
  const json& at(const json& parent, const std::string& key, const std::string& field) const {
    if (!parent.is_object() || !parent.contains(key)) fail(field, "missing");
    return parent.at(key);
  }
  int integer(const json& parent, const std::string& key, const std::string& field) const {
    const json& v = at(parent, key, field);
    // Far beyond any AO system (an ELT's MOAO: ~10^5 slopes), and within int.
    constexpr long kMax = 1L << 20;
    if (!v.is_number_integer() || v.get<long long>() < 1 || v.get<long long>() > kMax ||
        (v.is_number_unsigned() &&
         v.get<unsigned long long>() > static_cast<unsigned long long>(kMax)))
      fail(field, "expected an integer in [1, " + std::to_string(kMax) + "], got " + v.dump());
    return v.get<int>();
  }
  VectorXf vector(const json& v, Eigen::Index n, const std::string& field) const {
    if (!v.is_array()) fail(field, "expected an array");
    if (static_cast<Eigen::Index>(v.size()) != n)
      fail(field, "has " + std::to_string(v.size()) + " values, the architecture needs " +
                      std::to_string(n));
    VectorXf out(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const json& x = v[static_cast<std::size_t>(i)];
      if (!x.is_number() || !std::isfinite(x.get<double>()))
        fail(field + "[" + std::to_string(i) + "]", "not a finite number");
      if (std::fabs(x.get<double>()) > std::numeric_limits<float>::max())
        fail(field + "[" + std::to_string(i) + "]",
             x.dump() + " is beyond single precision (the network's floats: |value| <= 3.4e38)");
      out(i) = x.get<float>();
    }
    return out;
  }
  MatrixXf matrix(const json& v, Eigen::Index rows, Eigen::Index cols,
                         const std::string& field) const {
    if (!v.is_array()) fail(field, "expected an array of rows");
    if (static_cast<Eigen::Index>(v.size()) != rows)
      fail(field, "has " + std::to_string(v.size()) + " rows, the architecture needs " +
                      std::to_string(rows) + " (" + std::to_string(rows) + " x " +
                      std::to_string(cols) + ")");
    // Every row's length first: the matrix is allocated only for what the file holds.
    for (Eigen::Index i = 0; i < rows; ++i) {
      const json& r = v[static_cast<std::size_t>(i)];
      if (!r.is_array() || static_cast<Eigen::Index>(r.size()) != cols)
        fail(field + "[" + std::to_string(i) + "]",
             "expected an array of " + std::to_string(cols) + " values");
    }
    MatrixXf m(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i)
      m.row(i) = vector(v[static_cast<std::size_t>(i)], cols, field + "[" + std::to_string(i) + "]")
                     .transpose();
    return m;
  }

 private:
  const json& root_;
  std::string path_;
};

}  // namespace

std::string mlp_file_text(const Mlp& net, const nlohmann::json& record) {
  net.check();
  json j;
  j["format"] = "carmen-mlp";
  j["version"] = 1;
  j["architecture"] = {{"inputs", net.n_in()},
                       {"hidden", net.n_hidden()},
                       {"outputs", net.n_out()},
                       {"hidden_activation", "sigmoid"},
                       {"output_activation", "linear"}};
  j["units"] = {{"inputs", "arcsec (slopes, carmen order)"}, {"outputs", "nm (Noll 2..28)"}};
  j["scaling"] = {{"formula", "x_n = (x - in_offset) * in_scale; y = y_n / out_scale + out_offset"},
                  {"in_offset", vec(net.scaling.in_offset)},
                  {"in_scale", vec(net.scaling.in_scale)},
                  {"out_offset", vec(net.scaling.out_offset)},
                  {"out_scale", net.scaling.out_scale}};
  j["weights"] = {
      {"w1", mat(net.w1)}, {"b1", vec(net.b1)}, {"w2", mat(net.w2)}, {"b2", vec(net.b2)}};
  for (const auto& [k, v] : record.items()) j[k] = v;
  // nlohmann writes floats with the shortest representation that round-trips.
  return j.dump(1) + "\n";
}

void save_mlp(const std::string& path, const Mlp& net, const nlohmann::json& record) {
  try {
    write_file_atomically(path, mlp_file_text(net, record));
  } catch (const std::runtime_error& e) {
    throw WeightsError(e.what());
  }
}

Mlp load_mlp(const std::string& path, int expect_inputs, int expect_outputs,
             nlohmann::json* record) {
  json j;
  try {
    j = json::parse(read_input_file(path));
  } catch (const InputFileError& e) {
    throw WeightsError(e.what());
  } catch (const json::exception& e) {
    throw WeightsError(path + ": not valid JSON: " + e.what());
  }
  const Reader r(j, path);
  if (!j.is_object() || j.value("format", json()) != "carmen-mlp")
    r.fail("format", "not a carmen-mlp weight file");
  if (j.value("version", json()) != 1) r.fail("version", "unsupported (this carmen reads 1)");
  const json& arch = r.at(j, "architecture", "architecture");
  const int n_in = r.integer(arch, "inputs", "architecture.inputs");
  const int n_hid = r.integer(arch, "hidden", "architecture.hidden");
  const int n_out = r.integer(arch, "outputs", "architecture.outputs");
  if (arch.value("hidden_activation", json()) != "sigmoid")
    r.fail("architecture.hidden_activation", "only 'sigmoid' is supported");
  if (expect_inputs > 0 && n_in != expect_inputs)
    r.fail("architecture.inputs", "the network takes " + std::to_string(n_in) +
                                      " slopes, the data has " + std::to_string(expect_inputs));
  if (expect_outputs > 0 && n_out != expect_outputs)
    r.fail("architecture.outputs", "the network gives " + std::to_string(n_out) + " modes, " +
                                       std::to_string(expect_outputs) + " needed");
  const json& w = r.at(j, "weights", "weights");
  const json& s = r.at(j, "scaling", "scaling");
  Mlp net;
  net.w1 = r.matrix(r.at(w, "w1", "weights.w1"), n_hid, n_in, "weights.w1");
  net.b1 = r.vector(r.at(w, "b1", "weights.b1"), n_hid, "weights.b1");
  net.w2 = r.matrix(r.at(w, "w2", "weights.w2"), n_out, n_hid, "weights.w2");
  net.b2 = r.vector(r.at(w, "b2", "weights.b2"), n_out, "weights.b2");
  net.scaling.in_offset =
      r.vector(r.at(s, "in_offset", "scaling.in_offset"), n_in, "scaling.in_offset");
  net.scaling.in_scale =
      r.vector(r.at(s, "in_scale", "scaling.in_scale"), n_in, "scaling.in_scale");
  net.scaling.out_offset =
      r.vector(r.at(s, "out_offset", "scaling.out_offset"), n_out, "scaling.out_offset");
  const json& os = r.at(s, "out_scale", "scaling.out_scale");
  if (!os.is_number() || !(os.get<double>() > 0.0))
    r.fail("scaling.out_scale", "expected a positive number");
  net.scaling.out_scale = os.get<float>();
  net.check();
  if (record != nullptr) {
    *record = json::object();
    for (const char* k : {"training", "provenance"})
      if (j.contains(k)) (*record)[k] = j[k];
  }
  return net;
}

}  // namespace carmen::recon
