// SPDX-License-Identifier: Apache-2.0
// File helpers shared by the library's writers and the tools.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "p4pcal/base/error.h"

namespace p4pcal {

// Writes `contents` to `path` whole or not at all: a temporary file in the same directory,
// flushed, then renamed over `path`. On failure `path` is untouched and the error names it.
// A symbolic link is written through (its target replaced, the link kept), an existing file
// keeps its mode, a character device (/dev/null, a terminal) or a pipe with a reader (/dev/stdout
// of a pipeline) is written in place, a pipe without one is an error (never a wait), and any
// other non-regular file (a directory, a socket) is refused.
Status WriteFileAtomically(const std::string& path, const std::string& contents);

// Several files, whole or not at all: every temporary is written first, then all are renamed.
// On failure no named file has changed (a failed rename removes the remaining temporaries;
// renames already done cannot be undone, but only a concurrent change of the directory makes a
// rename fail once its temporary is written beside it).
Status WriteFilesAtomically(const std::vector<std::pair<std::string, std::string>>& path_and_contents);

// Whether `path` can be written as an output, checked before any work: its directory exists
// and is writable, and the path is not a directory. The error names the path.
Status CheckOutputPath(const std::string& path);

// A file a command reads or writes, with what named it (a flag such as "--csv"), for messages.
struct NamedFile {
  std::string name;
  std::string path;
};

// Checked before any work: every output can be written (CheckOutputPath), no output is one of
// the inputs, and no two outputs are one file, so that nothing a command reads or writes is
// clobbered by another of its outputs. One file: the same device and inode where the file exists
// (links and other spellings of the path followed), else the same resolved path. A character
// device or a pipe (/dev/null, /dev/stdout) is never a collision. The error names both flags and
// the paths.
Status CheckOutputFiles(const std::vector<NamedFile>& inputs, const std::vector<NamedFile>& outputs);

// Signals. While WriteFilesAtomically runs, SIGXFSZ and SIGPIPE raised by its own writes are
// held in the writing thread and taken as write errors (a file-size limit, `ulimit -f`, is
// "File too large" and the temporaries are removed), never the end of the process.
// InstallTerminationHandlers (for a program, the tool calls it first) handles every other signal
// that ends a process by default and can be caught: SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGALRM,
// SIGUSR1, SIGUSR2, SIGXCPU, SIGXFSZ, SIGVTALRM, SIGPROF (SIGPIPE keeps its quiet default, as in
// `p4pcal budget | head`; a write's own EPIPE is an error, above). Outside a write the process
// ends at once with one line "<program>: stopped by SIG...: no output was changed" on stderr
// (no temporary exists then); during a write the signal is held until the whole set is renamed
// (or the write has failed and removed its temporaries), then the process ends with "...: stopped
// by SIG... after its write: every output is whole or as it was"; a second signal while one is
// held ends it at once (a write into a pipe nobody drains must not make it unstoppable). Either way the
// default action follows (the exit status says which signal). SIGKILL and SIGSTOP cannot be caught:
// a SIGKILL during a write can leave a temporary `<output>.tmp.XXXXXX`, never a partial output.
void InstallTerminationHandlers(const char* program);

// Inputs are regular files (a FIFO, device or directory is refused, not read) of at most
// `max_bytes`, read to their end (a file whose size the kernel reports as 0, /proc/..., is read
// whole); symbolic links are followed. Errors name the path and the reason.
inline constexpr long long kMaxTextFileBytes = 64ll << 20;  // camera, design, target, corners files
inline constexpr long long kMaxImageFileBytes = 1ll << 30;
StatusOr<std::string> ReadFile(const std::string& path, long long max_bytes = kMaxTextFileBytes);

// A CSV field, quoted when it contains a comma, quote or newline (RFC 4180).
std::string CsvField(const std::string& field);
// A number in the shortest form that reads back to the same double, after rounding to
// `max_significant_digits` (17 keeps every double; 12 hides rounding such as 5.000000000000001
// from a degree-radian-degree round trip).
std::string FormatNumber(double value, int max_significant_digits = 17);
// "a,b,,c" -> {a, b, c}: a comma-separated list, empty items dropped (parameter names, flags' lists).
std::vector<std::string> SplitList(const std::string& text);
// Bytes in base64 (RFC 4648, padded): an image inside an SVG, as a data: URI.
std::string Base64(const std::string& bytes);

}  // namespace p4pcal
