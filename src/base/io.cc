// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/base/io.h"

#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <fstream>
#include <sstream>
#include <vector>

#include <fcntl.h>
#include <pthread.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/write_phase.h"

namespace p4pcal {

namespace {

// Writes `contents` to a new temporary beside `path`; its name in *temp_path.
Status WriteTemporary(const std::string& path, const std::string& contents, mode_t mode, std::string* temp_path_out) {
  std::vector<char> temp(path.begin(), path.end());
  const std::string suffix = ".tmp.XXXXXX";
  temp.insert(temp.end(), suffix.begin(), suffix.end());
  temp.push_back('\0');
  const int fd = mkstemp(temp.data());
  if (fd < 0) return Status::FileError(path + ": cannot create file: " + std::strerror(errno));
  const std::string temp_path(temp.data());
  size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string reason = std::strerror(errno);
      ::close(fd);
      std::remove(temp_path.c_str());
      return Status::FileError(path + ": write failed: " + reason);
    }
    written += static_cast<size_t>(n);
  }
  fchmod(fd, mode);  // mkstemp creates 0600
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temp_path.c_str());
    return Status::FileError(path + ": write failed: " + reason);
  }
  *temp_path_out = temp_path;
  return Status::Ok();
}

}  // namespace

Status WriteFileAtomically(const std::string& path, const std::string& contents) {
  return WriteFilesAtomically({{path, contents}});
}

namespace {

// Where an output really goes: through symbolic links to their final target (a dangling link's
// target is created), with the mode to give it (an existing file's own, else 0666 less the
// umask), or a character device (/dev/stdout, /dev/null) written in place, never replaced.
struct OutputTarget {
  std::string path;
  bool device = false;
  mode_t mode = 0644;
};

StatusOr<OutputTarget> ResolveOutput(const std::string& path) {
  OutputTarget out;
  out.path = path;
  // A device or a pipe, however it is reached (/dev/stdout of a shell pipeline links to
  // /proc/self/fd/1, whose target "pipe:[...]" is no path): written in place through the path.
  struct stat followed {};
  if (::stat(path.c_str(), &followed) == 0 && (S_ISCHR(followed.st_mode) || S_ISFIFO(followed.st_mode))) {
    out.device = true;
    return out;
  }
  for (int hops = 0;; ++hops) {
    struct stat st {};
    if (::lstat(out.path.c_str(), &st) != 0) {
      if (errno != ENOENT) return Status::FileError(path + ": " + std::strerror(errno));
      const mode_t mask = umask(0);
      umask(mask);
      out.mode = 0666 & ~mask;
      return out;
    }
    if (S_ISLNK(st.st_mode)) {
      if (hops >= 40) return Status::Error(path + ": too many levels of symbolic links");
      std::vector<char> target(4096);
      const ssize_t n = ::readlink(out.path.c_str(), target.data(), target.size() - 1);
      if (n < 0) return Status::FileError(path + ": " + std::strerror(errno));
      std::string next(target.data(), static_cast<size_t>(n));
      const size_t slash = out.path.find_last_of('/');
      if (next[0] != '/' && slash != std::string::npos) next = out.path.substr(0, slash + 1) + next;
      out.path = next;
      continue;
    }
    if (S_ISCHR(st.st_mode)) {
      out.device = true;
      return out;
    }
    if (S_ISDIR(st.st_mode)) return Status::FileError(path + ": is a directory, not a file");
    if (!S_ISREG(st.st_mode)) return Status::FileError(path + ": exists and is not a regular file");
    out.mode = st.st_mode & 07777;
    return out;
  }
}

Status WriteDevice(const OutputTarget& target, const std::string& name, const std::string& contents) {
  // Without blocking at the open: a pipe nobody reads is an error, not a wait.
  const int fd = ::open(target.path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    return Status::FileError(name + ": cannot open: " + (errno == ENXIO ? std::string("a pipe with no reader") : std::strerror(errno)));
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string reason = std::strerror(errno);
      ::close(fd);
      return Status::FileError(name + ": write failed: " + reason);
    }
    written += static_cast<size_t>(n);
  }
  ::close(fd);
  return Status::Ok();
}

// What makes two paths one file: "d<device>:<inode>" where it exists (links followed), else
// "p<resolved directory>/<name>" (a dangling link followed to where it would create the file);
// empty for a character device or a pipe, which is written in place and never collides.
std::string FileIdentity(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) return "";
    return "d" + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  }
  StatusOr<OutputTarget> target = ResolveOutput(path);
  const std::string resolved = target.ok() ? target->path : path;
  const size_t slash = resolved.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : resolved.substr(0, slash));
  const std::string name = slash == std::string::npos ? resolved : resolved.substr(slash + 1);
  char real[PATH_MAX];
  if (::realpath(dir.c_str(), real) == nullptr) return "p" + resolved;
  return "p" + std::string(real) + "/" + name;
}

}  // namespace

Status CheckOutputFiles(const std::vector<NamedFile>& inputs, const std::vector<NamedFile>& outputs) {
  std::vector<std::string> output_ids;
  for (const NamedFile& out : outputs) {
    if (Status s = CheckOutputPath(out.path); !s.ok()) return s;
    output_ids.push_back(FileIdentity(out.path));
  }
  for (size_t i = 0; i < outputs.size(); ++i) {
    if (output_ids[i].empty()) continue;
    for (size_t j = 0; j < i; ++j) {
      if (output_ids[j] == output_ids[i]) {
        return Status::Error(outputs[j].name + " " + outputs[j].path + " and " + outputs[i].name + " " + outputs[i].path +
                             " are one file: give each output its own path");
      }
    }
  }
  for (const NamedFile& in : inputs) {
    struct stat st {};
    if (in.path.empty() || ::stat(in.path.c_str(), &st) != 0) continue;  // not a file: its reader says so
    const std::string id = FileIdentity(in.path);
    if (id.empty()) continue;
    for (size_t i = 0; i < outputs.size(); ++i) {
      if (output_ids[i] == id) {
        return Status::Error(outputs[i].name + " " + outputs[i].path + " would overwrite the input " + in.name + " " +
                             in.path + ": give the output another path");
      }
    }
  }
  return Status::Ok();
}

Status WriteFilesAtomically(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<OutputTarget> targets;
  std::vector<std::string> ids;
  for (const auto& [path, contents] : files) {
    StatusOr<OutputTarget> t = ResolveOutput(path);
    if (!t.ok()) return t.status();
    targets.push_back(*t);
    ids.push_back(FileIdentity(path));
    for (size_t j = 0; j + 1 < ids.size(); ++j) {
      if (!ids.back().empty() && ids[j] == ids.back()) {
        return Status::Error(files[j].first + " and " + path + " are one file: each output needs its own path");
      }
    }
  }
  const internal::WritePhase phase;
  std::vector<std::string> temps(files.size());
  auto remove_all = [&](size_t from) {
    for (size_t i = from; i < temps.size(); ++i) {
      if (!temps[i].empty()) std::remove(temps[i].c_str());
    }
  };
  for (size_t i = 0; i < files.size(); ++i) {
    if (targets[i].device) continue;
    if (Status s = WriteTemporary(targets[i].path, files[i].second, targets[i].mode, &temps[i]); !s.ok()) {
      remove_all(0);
      return s;
    }
  }
  for (size_t i = 0; i < files.size(); ++i) {
    if (targets[i].device) {
      if (Status s = WriteDevice(targets[i], files[i].first, files[i].second); !s.ok()) {
        remove_all(i);
        return s;
      }
      continue;
    }
    if (std::rename(temps[i].c_str(), targets[i].path.c_str()) != 0) {
      const std::string reason = std::strerror(errno);
      remove_all(i);
      return Status::FileError(files[i].first + ": cannot replace file: " + reason);
    }
    temps[i].clear();
  }
  return Status::Ok();
}

Status CheckOutputPath(const std::string& path_given) {
  if (path_given.empty()) return Status::Error("empty output path");
  StatusOr<OutputTarget> target = ResolveOutput(path_given);
  if (!target.ok()) return target.status();
  if (target->device) return Status::Ok();
  const std::string& path = target->path;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return Status::FileError(path_given + ": is a directory, not a file");
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return Status::FileNotFound(path_given + ": directory " + dir + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0) return Status::FileError(path_given + ": directory " + dir + " is not writable");
  return Status::Ok();
}

StatusOr<std::string> ReadFile(const std::string& path, long long max_bytes) {
  // Opened without blocking (a FIFO would wait for a writer), then checked to be a regular file.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const std::string message = path + ": cannot open: " + std::strerror(errno);
    return errno == ENOENT || errno == ENOTDIR ? Status::FileNotFound(message) : Status::FileError(message);
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return Status::FileError(path + ": not a regular file");
  }
  if (st.st_size > max_bytes) {
    ::close(fd);
    return Status::Error(path + ": " + std::to_string(st.st_size) + " bytes is more than the limit of " +
                         std::to_string(max_bytes) + " bytes for this input");
  }
  // Read to the end, not to st_size: /proc and other pseudo-files report 0 bytes and hold more,
  // and a file may grow while it is read (the cap still holds).
  std::string text(static_cast<size_t>(std::max<long long>(st.st_size, 0)) + 1, '\0');
  size_t done = 0;
  for (;;) {
    if (done == text.size()) {
      if (static_cast<long long>(done) > max_bytes) {
        ::close(fd);
        return Status::Error(path + ": more than the limit of " + std::to_string(max_bytes) + " bytes for this input");
      }
      text.resize(std::min<size_t>(std::max<size_t>(2 * text.size(), 4096), static_cast<size_t>(max_bytes) + 1));
    }
    const ssize_t n = ::read(fd, &text[done], text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const std::string reason = std::strerror(errno);
      ::close(fd);
      return Status::FileError(path + ": read failed: " + reason);
    }
    if (n == 0) break;
    done += static_cast<size_t>(n);
  }
  if (static_cast<long long>(done) > max_bytes) {
    ::close(fd);
    return Status::Error(path + ": more than the limit of " + std::to_string(max_bytes) + " bytes for this input");
  }
  ::close(fd);
  text.resize(done);
  return text;
}

std::string CsvField(const std::string& field) {
  if (field.find_first_of(",\"\n\r") == std::string::npos) return field;
  std::string quoted = "\"";
  for (char c : field) {
    if (c == '"') quoted += '"';
    quoted += c;
  }
  return quoted + "\"";
}

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

std::string FormatNumber(double value, int max_significant_digits) {
  // std::to_chars and std::from_chars: the same digits as printf's %g, whatever the C locale.
  char buffer[64];
  auto print = [&buffer](double x, std::chars_format format, int precision) {
    return std::string(buffer, std::to_chars(buffer, buffer + sizeof(buffer), x, format, precision).ptr);
  };
  const std::string rounded = print(value, std::chars_format::general, max_significant_digits);
  if (!std::isfinite(value)) return rounded;  // inf, -inf, nan
  if (std::from_chars(rounded.data(), rounded.data() + rounded.size(), value).ec != std::errc()) {
    return rounded;  // rounding carried past the largest double
  }
  if (value == std::floor(value) && std::abs(value) < 1e15) return print(value, std::chars_format::fixed, 0);
  // The fewest significant digits that read back as the rounded value.
  for (int precision = 1; precision < max_significant_digits; ++precision) {
    const std::string shorter = print(value, std::chars_format::general, precision);
    double read = 0;
    std::from_chars(shorter.data(), shorter.data() + shorter.size(), read);
    if (read == value) return shorter;
  }
  return rounded;
}

std::string Base64(const std::string& bytes) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const size_t n = std::min<size_t>(3, bytes.size() - i);
    unsigned v = 0;
    for (size_t k = 0; k < 3; ++k) v = (v << 8) | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (size_t k = 0; k < 4; ++k) out += k <= n ? kDigits[(v >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

}  // namespace p4pcal
