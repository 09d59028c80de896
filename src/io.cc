#include "p4pcal/io.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace p4pcal {

namespace {

// Writes `contents` to a new temporary beside `path`; its name in *temp_path.
Status WriteTemporary(const std::string& path, const std::string& contents, std::string* temp_path_out) {
  std::vector<char> temp(path.begin(), path.end());
  const std::string suffix = ".tmp.XXXXXX";
  temp.insert(temp.end(), suffix.begin(), suffix.end());
  temp.push_back('\0');
  const int fd = mkstemp(temp.data());
  if (fd < 0) return Status::Error(path + ": cannot create file: " + std::strerror(errno));
  const std::string temp_path(temp.data());
  size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string reason = std::strerror(errno);
      ::close(fd);
      std::remove(temp_path.c_str());
      return Status::Error(path + ": write failed: " + reason);
    }
    written += static_cast<size_t>(n);
  }
  // Permissions as an ordinary new file (mkstemp creates 0600).
  const mode_t mask = umask(0);
  umask(mask);
  fchmod(fd, 0666 & ~mask);
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temp_path.c_str());
    return Status::Error(path + ": write failed: " + reason);
  }
  *temp_path_out = temp_path;
  return Status::Ok();
}

}  // namespace

Status WriteFileAtomically(const std::string& path, const std::string& contents) {
  return WriteFilesAtomically({{path, contents}});
}

Status WriteFilesAtomically(const std::vector<std::pair<std::string, std::string>>& files) {
  std::vector<std::string> temps;
  auto remove_all = [&](size_t from) {
    for (size_t i = from; i < temps.size(); ++i) std::remove(temps[i].c_str());
  };
  for (const auto& [path, contents] : files) {
    std::string temp;
    if (Status s = WriteTemporary(path, contents, &temp); !s.ok()) {
      remove_all(0);
      return s;
    }
    temps.push_back(temp);
  }
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string& path = files[i].first;
    const std::string& temp_path = temps[i];
    if (std::rename(temp_path.c_str(), path.c_str()) != 0) {
      const std::string reason = std::strerror(errno);
      remove_all(i);
      return Status::Error(path + ": cannot replace file: " + reason);
    }
  }
  return Status::Ok();
}

Status CheckOutputPath(const std::string& path) {
  if (path.empty()) return Status::Error("empty output path");
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) return Status::Error(path + ": is a directory, not a file");
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return Status::Error(path + ": directory " + dir + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0) return Status::Error(path + ": directory " + dir + " is not writable");
  return Status::Ok();
}

StatusOr<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Error(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Status::Error(path + ": read failed");
  return text.str();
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

std::string FormatNumber(double value, int max_significant_digits) {
  char buffer[64];
  char rounded[64];
  std::snprintf(rounded, sizeof(rounded), "%.*g", max_significant_digits, value);
  value = std::strtod(rounded, nullptr);
  if (value == std::floor(value) && std::abs(value) < 1e15) {
    std::snprintf(buffer, sizeof(buffer), "%.0f", value);
    return buffer;
  }
  for (int precision = 1; precision <= max_significant_digits; ++precision) {
    std::snprintf(buffer, sizeof(buffer), "%.*g", precision, value);
    if (std::strtod(buffer, nullptr) == value) break;
  }
  return buffer;
}

}  // namespace p4pcal
