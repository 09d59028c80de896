// File helpers shared by the library's writers and the tools.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "p4pcal/error.h"

namespace p4pcal {

// Writes `contents` to `path` whole or not at all: a temporary file in the same directory,
// flushed, then renamed over `path`. On failure `path` is untouched and the error names it.
// A symbolic link is written through (its target replaced, the link kept), an existing file
// keeps its mode, a character device (/dev/stdout, /dev/null) is written in place, and any other
// non-regular file (a directory, a FIFO, a socket) is refused.
Status WriteFileAtomically(const std::string& path, const std::string& contents);

// Several files, whole or not at all: every temporary is written first, then all are renamed.
// On failure no named file has changed (a failed rename removes the remaining temporaries;
// renames already done cannot be undone, but only a concurrent change of the directory makes a
// rename fail once its temporary is written beside it).
Status WriteFilesAtomically(const std::vector<std::pair<std::string, std::string>>& path_and_contents);

// Whether `path` can be written as an output, checked before any work: its directory exists
// and is writable, and the path is not a directory. The error names the path.
Status CheckOutputPath(const std::string& path);

// Inputs are regular files (a FIFO, device or directory is refused, not read) of at most
// `max_bytes`; symbolic links are followed. Errors name the path and the reason.
inline constexpr long long kMaxTextFileBytes = 64ll << 20;  // camera, design, target, corners files
inline constexpr long long kMaxImageFileBytes = 1ll << 30;
StatusOr<std::string> ReadFile(const std::string& path, long long max_bytes = kMaxTextFileBytes);

// A CSV field, quoted when it contains a comma, quote or newline (RFC 4180).
std::string CsvField(const std::string& field);
// A number in the shortest form that reads back to the same double, after rounding to
// `max_significant_digits` (17 keeps every double; 12 hides rounding such as 5.000000000000001
// from a degree-radian-degree round trip).
std::string FormatNumber(double value, int max_significant_digits = 17);

}  // namespace p4pcal
