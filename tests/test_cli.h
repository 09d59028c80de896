// SPDX-License-Identifier: Apache-2.0
// Runs the p4pcal binary for the command-line tests: exit code and combined output.
#pragma once

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/wait.h>

namespace p4pcal::testing {

struct RunResult {
  int exit_code;
  std::string output;  // stdout and stderr
};

// Runs a shell command line; its stdout and stderr together.
inline RunResult Shell(const std::string& command_line) {
  FILE* pipe = popen((command_line + " 2>&1").c_str(), "r");
  std::string output;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) output.append(buffer.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

inline RunResult P4pcal(const std::string& args) { return Shell(std::string(P4PCAL_BINARY) + " " + args); }

// A fresh, empty directory for one test's files.
inline std::filesystem::path TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("p4pcal_cli_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace p4pcal::testing
