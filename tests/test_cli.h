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

// calibrate's exit status on the real chessboard set (data/opencv-chessboard-9x6-left) with the
// default model, opencv5: 5, not usable yet, every file written. The model leaves a pattern fixed
// in the image (F 3.66, p 2e-19) whose offset in the top-right corner, 0.24 px, is 6 times the
// projection uncertainty there (0.039 px): the uncertainty is understated there (verdict.h).
inline constexpr int kChessboardSetExit = 5;
// The same on the fisheye set (data/fisheye-chessboard-9x6-left, 24.23 mm squares), kb4 and ds
// alike: offsets of 0.43 and 0.42 px in the top-left corner, 3.2 and 3.4 times the uncertainty.
inline constexpr int kFisheyeSetExit = 5;

inline RunResult P4pcal(const std::string& args) { return Shell(std::string(P4PCAL_BINARY) + " " + args); }

// A fresh, empty directory for one test's files.
inline std::filesystem::path TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("p4pcal_cli_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace p4pcal::testing
