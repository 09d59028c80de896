#include "cli.h"

#include <cerrno>
#include <chrono>
#include <memory>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <unistd.h>

#include "p4pcal/analysis/design.h"
#include "p4pcal/base/io.h"
#include "p4pcal/base/version.h"
#include "p4pcal/estimators/refine.h"
#include "p4pcal/formats/design_file.h"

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
    if (arg == "--version") {
      help_requested_ = version_requested_ = true;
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
  out << "  --help\n      this text\n"
      << "  --version\n      the version of p4pcal\n\n"
      << "exit status: 0 success, 1 bad input or no result, 2 bad flags or arguments\n\n"
      << "p4pcal " << Version() << "\n";
  return out.str();
}

int FlagParser::PrintHelp() const {
  if (version_requested_) {
    std::printf("p4pcal %s %s\n", command_.c_str(), Version());
  } else {
    std::fputs(Help().c_str(), stdout);
  }
  return kExitOk;
}

void AddDesignFlags(FlagParser* flags, DesignFlags* values) {
  flags->AddString("config", &values->config,
                   "system-design YAML (docs/config.md); default: the built-in seed design, "
                   "data/zhu2018_table1.yaml");
  flags->AddString("estimators", &values->estimators,
                   "comma-separated estimators overriding the file's list: paper, closed_form, refined");
  flags->AddString("visibility", &values->visibility,
                   "the target points each nominal pose sees, overriding the file's: all (each must image "
                   "inside the image), in_image[:MARGIN_PX] (those imaging at least MARGIN_PX px inside the "
                   "image's edge, in front of the camera), points:IDS (ids 0-based, e.g. 0-11,24)");
}

StatusOr<SystemDesign> DesignFromFlags(const FlagParser& flags, const DesignFlags& values, int* exit_code) {
  *exit_code = kExitUsage;
  if (flags.WasSet("config") && values.config.empty()) return Status::Error("--config: empty file name");
  *exit_code = kExitFailure;
  StatusOr<SystemDesign> design =
      values.config.empty() ? StatusOr<SystemDesign>(SeedDesign()) : LoadSystemDesign(values.config);
  if (!design.ok()) return design;
  *exit_code = kExitUsage;
  if (flags.WasSet("estimators")) {
    StatusOr<std::vector<Estimator>> list = ParseEstimatorList(values.estimators);
    if (!list.ok()) return list.status().WithContext("--estimators");
    design->estimators = *list;
  }
  if (flags.WasSet("visibility")) {
    StatusOr<Visibility> visibility = Visibility::Parse(values.visibility);
    if (!visibility.ok()) return visibility.status().WithContext("--visibility");
    *exit_code = kExitFailure;
    if (Status s = visibility->Validate(design->target); !s.ok()) return s.WithContext("--visibility");
    design->visibility = *visibility;
  }
  *exit_code = kExitFailure;
  return design;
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
  if (Status s = CheckPixelSigma(value, "--pixel-sigma", false); !s.ok()) return s;
  *sigma_px = value;
  return Status::Ok();
}

namespace {

// One progress line, rewritten in place: what is done, the rate and the time left, at most ten
// times a second (and always at the end).
class ProgressLine {
 public:
  explicit ProgressLine(std::string command) : command_(std::move(command)), start_(Clock::now()) {}

  // `done_text` such as "12 / 100 images"; `fraction` in [0, 1]; `rate_text` such as "35.2 images/s".
  void Show(double fraction, const std::string& done_text, double done_units, const std::string& unit) {
    const Clock::time_point now = Clock::now();
    const bool finished = fraction >= 1.0;
    if (!finished && shown_ && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    shown_ = true;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    std::string line = "\rp4pcal " + command_ + ": " + done_text;
    if (elapsed > 0 && done_units > 0) {
      line += ", " + FormatNumber(done_units / elapsed, 3) + " " + unit + "/s";
      if (!finished && fraction > 0) line += ", " + FormatNumber(elapsed * (1 - fraction) / fraction, 2) + " s left";
      if (finished) line += ", " + FormatNumber(elapsed, 3) + " s";
    }
    line += "\x1b[K";  // clear what a longer earlier line left
    std::fputs(line.c_str(), stderr);
    if (finished) std::fputc('\n', stderr);
    std::fflush(stderr);
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::string command_;
  Clock::time_point start_, last_;
  bool shown_ = false;
};

}  // namespace

std::function<void(long long, long long)> TerminalProgress(const std::string& command, const std::string& noun) {
  if (!isatty(STDERR_FILENO)) return nullptr;
  auto line = std::make_shared<ProgressLine>(command);
  return [line, noun](long long done, long long total) {
    line->Show(total > 0 ? static_cast<double>(done) / total : 1.0,
               std::to_string(done) + " / " + std::to_string(total) + " " + noun, static_cast<double>(done), noun);
  };
}

}  // namespace p4pcal::cli
