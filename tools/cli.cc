#include "cli.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <unistd.h>

#include "p4pcal/io.h"

namespace p4pcal::cli {

FlagParser::FlagParser(std::string command, std::string summary)
    : command_(std::move(command)), summary_(std::move(summary)) {}

void FlagParser::AddString(const std::string& name, std::string* value, const std::string& help) {
  flags_.push_back({name, Kind::kString, value, help, value->empty() ? "" : *value});
}
void FlagParser::AddInt(const std::string& name, int* value, const std::string& help) {
  flags_.push_back({name, Kind::kInt, value, help, std::to_string(*value)});
}
void FlagParser::AddDouble(const std::string& name, double* value, const std::string& help) {
  flags_.push_back({name, Kind::kDouble, value, help, FormatNumber(*value)});
}
void FlagParser::AddBool(const std::string& name, bool* value, const std::string& help) {
  flags_.push_back({name, Kind::kBool, value, help, *value ? "true" : "false"});
}

FlagParser::Flag* FlagParser::Find(const std::string& name) {
  for (Flag& flag : flags_) {
    if (flag.name == name) return &flag;
  }
  return nullptr;
}

bool FlagParser::WasSet(const std::string& name) const {
  for (const Flag& flag : flags_) {
    if (flag.name == name) return flag.set;
  }
  return false;
}

Status FlagParser::Assign(Flag* flag, const std::string& text) {
  const std::string where = "--" + flag->name;
  flag->set = true;
  switch (flag->kind) {
    case Kind::kString:
      *static_cast<std::string*>(flag->value) = text;
      return Status::Ok();
    case Kind::kInt: {
      char* end = nullptr;
      errno = 0;
      const long v = std::strtol(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || errno != 0 || v < -2147483647L || v > 2147483647L) {
        return Status::Error(where + ": expected an integer, got '" + text + "'");
      }
      *static_cast<int*>(flag->value) = static_cast<int>(v);
      return Status::Ok();
    }
    case Kind::kDouble: {
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !std::isfinite(v)) {
        return Status::Error(where + ": expected a number, got '" + text + "'");
      }
      *static_cast<double*>(flag->value) = v;
      return Status::Ok();
    }
    case Kind::kBool:
      if (text == "true" || text == "1" || text == "yes") {
        *static_cast<bool*>(flag->value) = true;
      } else if (text == "false" || text == "0" || text == "no") {
        *static_cast<bool*>(flag->value) = false;
      } else {
        return Status::Error(where + ": expected true or false, got '" + text + "'");
      }
      return Status::Ok();
  }
  return Status::Ok();
}

Status FlagParser::Parse(const std::vector<std::string>& args,
                         std::vector<std::string>* positional) {
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "--help" || arg == "-h" || arg == "--helpfull") {
      help_requested_ = true;
      continue;
    }
    if (arg.rfind("--", 0) != 0 || arg == "--") {
      if (positional == nullptr) return Status::Error("unexpected argument '" + arg + "'");
      positional->push_back(arg);
      continue;
    }
    const size_t eq = arg.find('=');
    std::string name = arg.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
    Flag* flag = Find(name);
    if (flag == nullptr && name.rfind("no", 0) == 0 && eq == std::string::npos) {
      Flag* negated = Find(name.substr(2));
      if (negated != nullptr && negated->kind == Kind::kBool) {
        negated->set = true;
        *static_cast<bool*>(negated->value) = false;
        continue;
      }
    }
    if (flag == nullptr) {
      return Status::Error("unknown flag --" + name + " (see p4pcal " + command_ + " --help)");
    }
    if (eq != std::string::npos) {
      if (Status s = Assign(flag, arg.substr(eq + 1)); !s.ok()) return s;
    } else if (flag->kind == Kind::kBool) {
      flag->set = true;
      *static_cast<bool*>(flag->value) = true;
    } else {
      if (i + 1 >= args.size()) return Status::Error("--" + name + ": missing value");
      if (Status s = Assign(flag, args[++i]); !s.ok()) return s;
    }
  }
  return Status::Ok();
}

std::string FlagParser::Help() const {
  std::ostringstream out;
  out << "usage: p4pcal " << command_ << " [flags]\n\n" << summary_ << "\n\nflags:\n";
  for (const Flag& flag : flags_) {
    std::string head = "  --" + flag.name;
    if (flag.kind != Kind::kBool) head += "=" + std::string(flag.kind == Kind::kString ? "S" : "N");
    out << head << "\n      " << flag.help;
    if (!flag.default_text.empty()) out << " (default: " << flag.default_text << ")";
    out << "\n";
  }
  out << "  --help\n      this text\n\n"
      << "exit status: 0 success, 1 bad input or no result, 2 bad flags or arguments\n";
  return out.str();
}

int Fail(const std::string& command, const std::string& message, int code) {
  std::fprintf(stderr, "p4pcal %s: %s\n", command.c_str(), message.c_str());
  return code;
}

Status ParsePixelSigma(const std::string& text, double* sigma_px) {
  if (text == "auto") {
    *sigma_px = 0.0;
    return Status::Ok();
  }
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(value > 0) || !std::isfinite(value)) {
    return Status::Error("--pixel-sigma: expected a positive number of px or auto, got '" + text + "'");
  }
  *sigma_px = value;
  return Status::Ok();
}

std::function<void(int, int)> TerminalProgress(const std::string& command, const std::string& noun) {
  if (!isatty(STDERR_FILENO)) return nullptr;
  return [command, noun](int done, int total) {
    std::fprintf(stderr, "\rp4pcal %s: %d / %d %s", command.c_str(), done, total, noun.c_str());
    if (done == total) std::fputc('\n', stderr);
    std::fflush(stderr);
  };
}

}  // namespace p4pcal::cli
