// SPDX-License-Identifier: Apache-2.0
#include "terminal.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>

#include <unistd.h>

#include "p4pcal/base/io.h"

namespace p4pcal::cli {

std::string Printable(const std::string& text) {
  std::string out;
  for (char c : text) {
    const unsigned char byte = static_cast<unsigned char>(c);
    if (byte >= 0x20 && byte != 0x7f) {
      out += c;
      continue;
    }
    char escaped[8];
    std::snprintf(escaped, sizeof(escaped), "\\x%02x", byte);
    out += escaped;
  }
  return out;
}

namespace {

// One progress line, rewritten in place: what is done, the rate and the time left, at most ten
// times a second (and always at the end).
// On a terminal the line is redrawn at most every 0.1 s; in a pipe or a log (`terminal` false) a
// whole line is written every kPipeProgressSeconds once a run has taken that long, and none for a
// shorter run, so that a long run in a pipe says how far it is and what is left.
constexpr double kPipeProgressSeconds = 10;

class ProgressLine {
 public:
  ProgressLine(std::string command, bool terminal)
      : command_(std::move(command)), terminal_(terminal), start_(Clock::now()), last_(start_) {}

  // `done_text` such as "12 / 100 images"; `fraction` in [0, 1]; `rate_text` such as "35.2 images/s".
  void Show(double fraction, const std::string& done_text, double done_units, const std::string& unit) {
    const Clock::time_point now = Clock::now();
    const bool finished = fraction >= 1.0;
    if (!terminal_) {
      if (std::chrono::duration<double>(now - last_).count() < kPipeProgressSeconds || (finished && !shown_)) return;
    } else if (!finished && shown_ && now - last_ < std::chrono::milliseconds(100)) {
      return;
    }
    last_ = now;
    shown_ = true;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    std::string line = std::string(terminal_ ? "\r" : "") + "p4pcal " + command_ + ": " + done_text;
    if (elapsed > 0 && done_units > 0) {
      line += ", " + FormatNumber(done_units / elapsed, 3) + " " + unit + "/s";
      if (!finished && fraction > 0) line += ", " + FormatNumber(elapsed * (1 - fraction) / fraction, 2) + " s left";
      if (finished) line += ", " + FormatNumber(elapsed, 3) + " s";
    }
    if (terminal_) line += "\x1b[K";  // clear what a longer earlier line left
    std::fputs(line.c_str(), stderr);
    if (finished || !terminal_) std::fputc('\n', stderr);
    std::fflush(stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::string command_;
  bool terminal_;
  Clock::time_point start_, last_;
  bool shown_ = false;
};

}  // namespace

std::function<void(long long, long long)> TerminalProgress(const std::string& command, const std::string& noun) {
  auto line = std::make_shared<ProgressLine>(command, isatty(STDERR_FILENO) != 0);
  return [line, noun](long long done, long long total) {
    line->Show(total > 0 ? static_cast<double>(done) / total : 1.0,
               std::to_string(done) + " / " + std::to_string(total) + " " + noun, static_cast<double>(done), noun);
  };
}

int ColumnWidth(const std::vector<std::string>& cells, int at_least) {
  size_t width = static_cast<size_t>(std::max(at_least, 0));
  for (const std::string& cell : cells) width = std::max(width, cell.size());
  return static_cast<int>(width);
}

}  // namespace p4pcal::cli
