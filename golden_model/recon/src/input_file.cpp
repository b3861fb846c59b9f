#include "carmen/recon/input_file.h"

#include <fstream>
#include <iterator>

namespace carmen::recon {

namespace fs = std::filesystem;

void check_input_file(const fs::path& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw InputFileError(path.string() + ": no such file");
  if (fs::is_directory(st))
    throw InputFileError(path.string() + ": is a directory, expected a file");
  if (!fs::is_regular_file(st))
    throw InputFileError(path.string() + ": not a regular file (a device, a pipe or a socket)");
}

std::string read_input_file(const fs::path& path) {
  check_input_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputFileError(path.string() + ": cannot open the file (permissions?)");
  std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (in.bad()) throw InputFileError(path.string() + ": read error");
  return text;
}

}  // namespace carmen::recon
