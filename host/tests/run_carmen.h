// The carmen executable as the tests run it (CARMEN_EXE), reading files back, and a fixture
// with a directory of its own per test.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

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

/// A fresh directory per test, <tmp>/carmen_<stem>_<pid>_<test name>, removed after it: tests
/// of one binary run in parallel under ctest.
class DirTest : public ::testing::Test {
 protected:
  explicit DirTest(const std::string& stem) : stem_(stem) {}
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("carmen_" + stem_ + "_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;

 private:
  std::string stem_;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace carmen::testing_cli
