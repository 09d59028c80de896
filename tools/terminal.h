// SPDX-License-Identifier: Apache-2.0
// What the commands show on the terminal: text from the user's files made printable, and the
// progress line of a long run.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace p4pcal::cli {

// Text from the user's files (a file name, a message that quotes one) as the terminal shows it:
// control characters (bytes below 0x20 and 0x7f) as \xNN, so that a file named
// "x\e[2J.jpg" is printed, not obeyed. Every name and message the commands print goes through it.
std::string Printable(const std::string& text);

// A table column's width: the longest of `cells` (as printed), at least `at_least` characters.
int ColumnWidth(const std::vector<std::string>& cells, int at_least);

// A progress line on stderr: count, rate and time left ("12 / 100 images, 35.2 images/s, 2.5 s
// left"), redrawn on a terminal; in a pipe or a log, a line every 10 s of a run that takes longer
// (none for a shorter one). Called from one thread.
std::function<void(long long done, long long total)> TerminalProgress(const std::string& command,
                                                                      const std::string& noun);

}  // namespace p4pcal::cli
