// The carmen executable as the tests run it (CARMEN_EXE), and reading files back.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace carmen::testing_cli {

struct RunResult {
  int code;
  std::string output;  ///< stdout + stderr
};

/// Runs `carmen ARGS` (through the shell, so ARGS may redirect), stdout and stderr together;
/// `env` ("NAME=value ...") is put before the command.
inline RunResult run(const std::string& args, const std::string& env = "") {
  const std::string cmd = env + " " + std::string(CARMEN_EXE) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int status = p ? pclose(p) : -1;
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace carmen::testing_cli
