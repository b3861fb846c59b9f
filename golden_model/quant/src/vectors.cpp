#include "carmen/quant/vectors.h"

#include <fstream>
#include <sstream>

#include "carmen/quant/rom.h"
#include "carmen/recon/atomic_file.h"

namespace carmen::quant {

namespace {

constexpr char kMagic[] = "// carmen-vectors 1";

std::string shape_line(const QuantizedNetwork& q) {
  return "// inputs " + std::to_string(q.n_in()) + " " + q.precision.input.name() + " outputs " +
         std::to_string(q.n_out()) + " " + q.precision.output.name();
}

/// The header's shape line against the network's, field by field: a VectorsError naming the
/// first that differs.
void check_shape_line(const std::string& line, const QuantizedNetwork& q,
                      const std::string& where) {
  std::istringstream in(line);
  std::string slashes, inputs, n_in, f_in, outputs, n_out, f_out;
  in >> slashes >> inputs >> n_in >> f_in >> outputs >> n_out >> f_out;
  if (slashes != "//" || inputs != "inputs" || outputs != "outputs" || f_out.empty())
    throw VectorsError(where + ": '" + line + "' is not a shape line ('" + shape_line(q) + "')");
  const std::pair<std::string, std::string> fields[] = {{n_in, std::to_string(q.n_in())},
                                                        {f_in, q.precision.input.name()},
                                                        {n_out, std::to_string(q.n_out())},
                                                        {f_out, q.precision.output.name()}};
  const char* names[] = {"architecture.inputs", "formats.input", "architecture.outputs",
                         "formats.output"};
  for (int k = 0; k < 4; ++k)
    if (fields[k].first != fields[k].second)
      throw VectorsError(where + ": the vectors have " + fields[k].first + ", the network's " +
                         names[k] + " is " + fields[k].second);
}

/// A hex word of `f`'s width, sign-extended; throws naming the place.
std::int64_t parse_word(const std::string& tok, const Format& f, const std::string& where) {
  const int digits = (f.width + 3) / 4;
  std::uint64_t u = 0;
  bool ok = !tok.empty() && static_cast<int>(tok.size()) <= digits;
  for (char c : tok) {
    const int d = c >= '0' && c <= '9'   ? c - '0'
                  : c >= 'a' && c <= 'f' ? c - 'a' + 10
                  : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                         : -1;
    ok = ok && d >= 0;
    u = u * 16 + static_cast<std::uint64_t>(d < 0 ? 0 : d);
  }
  const std::uint64_t mask = (std::uint64_t{1} << f.width) - 1;
  if (!ok || (u & ~mask))
    throw VectorsError(where + ": '" + tok + "' is not a " + std::to_string(f.width) +
                       "-bit hex word (" + f.name() + ")");
  if (f.is_signed && ((u >> (f.width - 1)) & 1)) u |= ~mask;
  return static_cast<std::int64_t>(u);
}

}  // namespace

void write_vectors(const std::string& path, const QuantizedNetwork& q, const TestVectors& v) {
  if (v.inputs.rows() != q.n_in() || v.outputs.rows() != q.n_out() ||
      v.inputs.cols() != v.outputs.cols())
    throw std::invalid_argument(path + ": vectors of another shape than the network's");
  std::ostringstream os;
  os << kMagic << "\n" << shape_line(q) << "\n";
  for (const std::string& c : v.comments) os << "// " << c << "\n";
  for (Eigen::Index k = 0; k < v.inputs.cols(); ++k) {
    for (int i = 0; i < q.n_in(); ++i) os << to_hex(v.inputs(i, k), q.precision.input.width) << ' ';
    for (int m = 0; m < q.n_out(); ++m)
      os << to_hex(v.outputs(m, k), q.precision.output.width) << (m + 1 < q.n_out() ? ' ' : '\n');
  }
  recon::write_file_atomically(path, os.str());
}

TestVectors read_vectors(const std::string& path, const QuantizedNetwork& q) {
  std::ifstream in(path);
  if (!in) throw VectorsError(path + ": cannot open the vectors file");
  std::string line;
  if (!std::getline(in, line) || line != kMagic)
    throw VectorsError(path + ":1: not a carmen-vectors file (expected '" + kMagic + "')");
  if (!std::getline(in, line)) throw VectorsError(path + ":2: no shape line");
  check_shape_line(line, q, path + ":2");
  TestVectors v;
  std::vector<std::int64_t> words;
  long frames = 0;
  for (int lineno = 3; std::getline(in, line); ++lineno) {
    if (line.rfind("//", 0) == 0) {
      if (frames == 0) v.comments.push_back(line.size() > 3 ? line.substr(3) : "");
      continue;
    }
    const std::string where = path + ":" + std::to_string(lineno);
    std::istringstream ls(line);
    std::string tok;
    int n = 0;
    for (; ls >> tok; ++n) {
      if (n >= q.n_in() + q.n_out())
        throw VectorsError(where + ": more than " + std::to_string(q.n_in() + q.n_out()) +
                           " words");
      words.push_back(parse_word(tok, n < q.n_in() ? q.precision.input : q.precision.output,
                                 where));
    }
    if (n == 0) continue;
    if (n != q.n_in() + q.n_out())
      throw VectorsError(where + ": " + std::to_string(n) + " words, a frame has " +
                         std::to_string(q.n_in()) + " inputs and " + std::to_string(q.n_out()) +
                         " outputs");
    ++frames;
  }
  if (frames == 0) throw VectorsError(path + ": no frames");
  const Eigen::Map<const RawMatrix> all(words.data(), q.n_in() + q.n_out(), frames);
  v.inputs = all.topRows(q.n_in());
  v.outputs = all.bottomRows(q.n_out());
  return v;
}

}  // namespace carmen::quant
