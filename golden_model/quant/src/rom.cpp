#include "carmen/quant/rom.h"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "carmen/recon/atomic_file.h"
#include "carmen/recon/input_file.h"

namespace carmen::quant {

namespace {

std::uint64_t mask(int width) {
  return width >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << width) - 1;
}

int hex_digits(int width) { return (width + 3) / 4; }

std::int64_t extend(std::uint64_t v, int width, bool is_signed) {
  v &= mask(width);
  if (is_signed && width < 64 && (v >> (width - 1)) & 1) v |= ~mask(width);
  return static_cast<std::int64_t>(v);
}

void check_width(int width, const std::string& path) {
  if (width < 1 || width > 64)
    throw RomError(path + ": word width must be in [1, 64], got " + std::to_string(width));
}

std::string slurp(const std::string& path) {
  try {
    return recon::read_input_file(path);
  } catch (const recon::InputFileError& e) {
    throw RomError(e.what());
  }
}

/// Parses one hex word of at most `width` bits; throws naming the file and line.
std::uint64_t parse_hex(const std::string& tok, int width, const std::string& path, int line) {
  if (tok.empty() || tok.size() > static_cast<std::size_t>(hex_digits(width)))
    throw RomError(path + ":" + std::to_string(line) + ": '" + tok + "' is not a " +
                   std::to_string(width) + "-bit hex word");
  std::uint64_t v = 0;
  for (char c : tok) {
    int d;
    if (c >= '0' && c <= '9')
      d = c - '0';
    else if (c >= 'a' && c <= 'f')
      d = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F')
      d = c - 'A' + 10;
    else
      throw RomError(path + ":" + std::to_string(line) + ": '" + tok + "' is not hex");
    v = v * 16 + static_cast<std::uint64_t>(d);
  }
  if (v & ~mask(width))
    throw RomError(path + ":" + std::to_string(line) + ": '" + tok + "' is wider than " +
                   std::to_string(width) + " bits");
  return v;
}

}  // namespace

std::string to_hex(std::int64_t raw, int width) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%0*llx", hex_digits(width),
                static_cast<unsigned long long>(static_cast<std::uint64_t>(raw) & mask(width)));
  return buf;
}

void write_rom(const std::string& path, RomFormat format, const RomImage& rom,
               const std::vector<std::string>& header) {
  check_width(rom.width, path);
  std::ostringstream os;
  const std::size_t depth = rom.words.size();
  switch (format) {
    case RomFormat::kMem:
      for (const auto& h : header) os << "// " << h << "\n";
      for (auto w : rom.words) os << to_hex(w, rom.width) << "\n";
      break;
    case RomFormat::kCoe:
      for (const auto& h : header) os << "; " << h << "\n";
      os << "memory_initialization_radix=16;\nmemory_initialization_vector=\n";
      for (std::size_t i = 0; i < depth; ++i)
        os << to_hex(rom.words[i], rom.width) << (i + 1 < depth ? ",\n" : ";\n");
      break;
    case RomFormat::kMif:
      for (const auto& h : header) os << "-- " << h << "\n";
      os << "WIDTH=" << rom.width << ";\nDEPTH=" << depth
         << ";\nADDRESS_RADIX=HEX;\nDATA_RADIX=HEX;\nCONTENT BEGIN\n";
      for (std::size_t i = 0; i < depth; ++i)
        os << "  " << to_hex(static_cast<std::int64_t>(i), 32) << " : "
           << to_hex(rom.words[i], rom.width) << ";\n";
      os << "END;\n";
      break;
    case RomFormat::kBin: {
      const int bytes = (rom.width + 7) / 8;
      for (auto w : rom.words) {
        const std::uint64_t v = static_cast<std::uint64_t>(w) & mask(rom.width);
        for (int b = 0; b < bytes; ++b) os.put(static_cast<char>((v >> (8 * b)) & 0xff));
      }
      break;
    }
  }
  try {
    recon::write_file_atomically(path, os.str());
  } catch (const std::runtime_error& e) {
    throw RomError(e.what());
  }
}

RomImage read_rom(const std::string& path, RomFormat format, int width, std::size_t depth,
                  bool is_signed) {
  check_width(width, path);
  const std::string text = slurp(path);
  RomImage rom;
  rom.width = width;
  if (format == RomFormat::kBin) {
    const std::size_t bytes = static_cast<std::size_t>((width + 7) / 8);
    if (text.size() % bytes != 0 || text.size() / bytes != depth)  // bytes * depth may wrap
      throw RomError(path + ": " + std::to_string(text.size()) + " bytes, expected " +
                     std::to_string(depth) + " words of " + std::to_string(bytes) + " bytes");
    for (std::size_t i = 0; i < depth; ++i) {
      std::uint64_t v = 0;
      for (std::size_t b = 0; b < bytes; ++b)
        v |= static_cast<std::uint64_t>(static_cast<unsigned char>(text[i * bytes + b])) << (8 * b);
      if (v & ~mask(width))
        throw RomError(path + ": word " + std::to_string(i) + " is wider than " +
                       std::to_string(width) + " bits");
      rom.words.push_back(extend(v, width, is_signed));
    }
    return rom;
  }
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  bool in_vector = false, in_content = false;
  while (std::getline(in, line)) {
    ++lineno;
    // Strip the comments of every format (.mem "//", .coe leading ";", .mif leading "--").
    const auto slash = line.find("//");
    if (slash != std::string::npos) line.erase(slash);
    if (format == RomFormat::kCoe && !line.empty() && line[0] == ';') continue;
    if (format == RomFormat::kMif && line.rfind("--", 0) == 0) continue;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    line = line.substr(first, line.find_last_not_of(" \t\r") - first + 1);
    if (format == RomFormat::kMem) {
      rom.words.push_back(extend(parse_hex(line, width, path, lineno), width, is_signed));
    } else if (format == RomFormat::kCoe) {
      if (line.rfind("memory_initialization_radix", 0) == 0) {
        if (line != "memory_initialization_radix=16;")
          throw RomError(path + ":" + std::to_string(lineno) + ": only radix 16 is read");
        continue;
      }
      if (line.rfind("memory_initialization_vector=", 0) == 0) {
        in_vector = true;
        continue;
      }
      if (!in_vector) throw RomError(path + ":" + std::to_string(lineno) + ": unexpected line");
      const char end = line.back();
      if (end == ',' || end == ';') line.pop_back();
      rom.words.push_back(extend(parse_hex(line, width, path, lineno), width, is_signed));
    } else {  // kMif
      if (!in_content) {
        if (line.rfind("WIDTH=", 0) == 0 && line != "WIDTH=" + std::to_string(width) + ";")
          throw RomError(path + ": " + line + " but " + std::to_string(width) + " bits expected");
        if (line.rfind("DEPTH=", 0) == 0 && line != "DEPTH=" + std::to_string(depth) + ";")
          throw RomError(path + ": " + line + " but " + std::to_string(depth) + " words expected");
        if (line == "CONTENT BEGIN") in_content = true;
        continue;
      }
      if (line == "END;") break;
      const auto colon = line.find(':');
      if (colon == std::string::npos || line.back() != ';')
        throw RomError(path + ":" + std::to_string(lineno) + ": expected 'address : data;'");
      std::string data = line.substr(colon + 1);
      data.pop_back();
      data.erase(0, data.find_first_not_of(' '));
      rom.words.push_back(extend(parse_hex(data, width, path, lineno), width, is_signed));
    }
  }
  if (rom.words.size() != depth)
    throw RomError(path + ": " + std::to_string(rom.words.size()) + " words, expected " +
                   std::to_string(depth));
  return rom;
}

// SHA-256, FIPS 180-4.
std::string sha256(const std::string& bytes) {
  static constexpr std::array<std::uint32_t, 64> k = {
      0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4,
      0xab1c5ed5, 0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe,
      0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f,
      0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7,
      0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc,
      0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b,
      0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116,
      0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
      0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
      0xc67178f2};
  std::uint32_t h[8] = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                        0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  auto rotr = [](std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); };
  std::string msg = bytes;
  const std::uint64_t bit_len = static_cast<std::uint64_t>(bytes.size()) * 8;
  msg.push_back(static_cast<char>(0x80));
  while (msg.size() % 64 != 56) msg.push_back('\0');
  for (int i = 7; i >= 0; --i) msg.push_back(static_cast<char>((bit_len >> (8 * i)) & 0xff));
  for (std::size_t off = 0; off < msg.size(); off += 64) {
    std::uint32_t w[64];
    for (int i = 0; i < 16; ++i) {
      w[i] = 0;
      for (int b = 0; b < 4; ++b)
        w[i] = (w[i] << 8) | static_cast<unsigned char>(msg[off + 4 * i + b]);
    }
    for (int i = 16; i < 64; ++i) {
      const std::uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
      const std::uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
      w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    std::uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4], f = h[5], g = h[6], hh = h[7];
    for (int i = 0; i < 64; ++i) {
      const std::uint32_t s1 = rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25);
      const std::uint32_t ch = (e & f) ^ (~e & g);
      const std::uint32_t t1 = hh + s1 + ch + k[static_cast<std::size_t>(i)] + w[i];
      const std::uint32_t s0 = rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22);
      const std::uint32_t maj = (a & b) ^ (a & c) ^ (b & c);
      const std::uint32_t t2 = s0 + maj;
      hh = g;
      g = f;
      f = e;
      e = d + t1;
      d = c;
      c = b;
      b = a;
      a = t1 + t2;
    }
    h[0] += a;
    h[1] += b;
    h[2] += c;
    h[3] += d;
    h[4] += e;
    h[5] += f;
    h[6] += g;
    h[7] += hh;
  }
  char out[65];
  for (int i = 0; i < 8; ++i) std::snprintf(out + 8 * i, 9, "%08x", h[i]);
  return std::string(out, 64);
}

std::string sha256_file(const std::string& path) { return sha256(slurp(path)); }

}  // namespace carmen::quant
