// SPDX-License-Identifier: Apache-2.0
#include "cli.h"

#include <algorithm>
#include <cctype>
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
#include "p4pcal/base/run_control.h"
#include "p4pcal/base/version.h"
#include "p4pcal/estimators/refine.h"
#include "p4pcal/formats/design_file.h"
#include "p4pcal/formats/rig_file.h"

namespace p4pcal::cli {

FlagParser::FlagParser(std::string command, std::string summary)
    : command_(std::move(command)), summary_(std::move(summary)) {}

void FlagParser::AddString(const std::string& name, std::string* value, const std::string& help,
                           const std::string& placeholder) {
  flags_.push_back({name, Kind::kString, value, help, value->empty() ? "" : *value, false, {}, false, placeholder});
}
void FlagParser::AddStrings(const std::string& name, std::vector<std::string>* values, const std::string& help,
                            const std::string& placeholder) {
  flags_.push_back({name, Kind::kStrings, values, help, "", false, {}, false, placeholder});
}
void FlagParser::AddInt(const std::string& name, int* value, const std::string& help, const std::string& placeholder) {
  flags_.push_back({name, Kind::kInt, value, help, std::to_string(*value), false, {}, false, placeholder});
}
void FlagParser::AddDouble(const std::string& name, double* value, const std::string& help,
                           const std::string& placeholder) {
  flags_.push_back({name, Kind::kDouble, value, help, FormatNumber(*value), false, {}, false, placeholder});
}
void FlagParser::AddBool(const std::string& name, bool* value, const std::string& help) {
  flags_.push_back({name, Kind::kBool, value, help, *value ? "true" : "false", false, {}, false, ""});
}

void FlagParser::AddChoice(const std::string& name, std::string* value, const std::vector<std::string>& choices,
                           const std::string& help, bool per_name) {
  flags_.push_back({name, Kind::kString, value, help, *value, false, choices, per_name, ""});
}

namespace {

bool Mentions(const std::string& help, const std::string& word) {
  for (size_t at = help.find(word); at != std::string::npos; at = help.find(word, at + 1)) {
    const bool left = at == 0 || !std::isalnum(static_cast<unsigned char>(help[at - 1]));
    const size_t end = at + word.size();
    const bool right = end >= help.size() || !std::isalnum(static_cast<unsigned char>(help[end]));
    if (left && right) return true;
  }
  return false;
}

// The help's leading upper-case token ("AZ,PITCH,ROLL[,TX,TY,TZ] (deg, mm): ..."), or empty.
std::string LeadingPlaceholder(const std::string& help) {
  size_t end = 0;
  int upper = 0;
  while (end < help.size() && help[end] != ' ') {
    const unsigned char c = static_cast<unsigned char>(help[end]);
    if (std::islower(c)) return "";
    upper += std::isupper(c) ? 1 : 0;
    ++end;
  }
  if (end > 0 && help[end - 1] == ':') --end;
  return upper >= 2 ? help.substr(0, end) : "";
}

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t next = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = row[j];
      row[j] = next;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string FlagParser::Placeholder(const Flag& flag) {
  if (!flag.choices.empty()) {
    std::string text;
    for (const std::string& c : flag.choices) text += (text.empty() ? "" : "|") + c;
    return text;
  }
  if (!flag.placeholder.empty()) return flag.placeholder;
  const std::string& help = flag.help;
  if (std::string lead = LeadingPlaceholder(help); !lead.empty()) return lead;
  switch (flag.kind) {
    case Kind::kBool:
      return "";
    case Kind::kStrings:
      return "VALUE";
    case Kind::kInt:
      return "N";
    case Kind::kDouble:
      for (const char* unit : {"px", "mm", "deg"}) {
        if (Mentions(help, unit)) return std::string(unit) == "px" ? "PX" : std::string(unit) == "mm" ? "MM" : "DEG";
      }
      return help.find('%') != std::string::npos ? "PERCENT" : "X";
    case Kind::kString:
      if (flag.name.find("target") != std::string::npos) return "SPEC";
      if (flag.name == "images") return "PATH";
      return Mentions(help, "directory") ? "DIR" : "FILE";
  }
  return "";
}

std::string FlagParser::Nearest(const std::string& name) const {
  std::vector<std::string> names;
  for (const Flag& flag : flags_) names.push_back(flag.name);
  return NearestName(name, names);
}

std::string NearestName(const std::string& name, const std::vector<std::string>& names) {
  std::string best;
  size_t best_distance = std::string::npos;
  for (const std::string& candidate : names) {
    const size_t d = EditDistance(name, candidate);
    if (d < best_distance) best_distance = d, best = candidate;
  }
  // A typo: at most 2 edits, and fewer than a third of the name's letters.
  return best_distance <= 2 && 3 * best_distance < std::max<size_t>(name.size(), 3) ? best : "";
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
      // An empty value would read as the flag left out (--shard '' ran the whole batch).
      if (text.empty()) return Status::Error(where + ": an empty value (give " + Placeholder(*flag) + ", or leave the flag out)");
      // A choice may take parameters after a colon (splined:3:30:20:170): the command parses them.
      if (!flag->choices.empty()) {
        for (std::string item : flag->per_name ? CommaItems(text) : std::vector<std::string>{text}) {
          if (const size_t eq = item.find('='); flag->per_name && eq != std::string::npos) item = item.substr(eq + 1);
          if (std::find(flag->choices.begin(), flag->choices.end(), item.substr(0, item.find(':'))) == flag->choices.end()) {
            return Status::Error(where + ": '" + item + "' is not one of " + Placeholder(*flag));
          }
        }
      }
      *static_cast<std::string*>(flag->value) = text;
      return Status::Ok();
    case Kind::kStrings:
      if (text.empty()) return Status::Error(where + ": an empty value (give " + Placeholder(*flag) + ", or leave the flag out)");
      static_cast<std::vector<std::string>*>(flag->value)->push_back(text);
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
      const std::string nearest = Nearest(name);
      return Status::Error("unknown flag --" + name + (nearest.empty() ? "" : "; did you mean --" + nearest + "?") +
                           " (see p4pcal " + command_ + " --help)");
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
    if (flag.kind != Kind::kBool) head += "=" + Placeholder(flag);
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
                   "comma-separated estimators overriding the file's list: paper, closed_form, refined", "LIST");
  flags->AddString("visibility", &values->visibility,
                   "the target points each nominal pose sees, overriding the file's: all (each must image "
                   "inside the image), in_image[:MARGIN_PX] (those imaging at least MARGIN_PX px inside the "
                   "image's edge, in front of the camera), points:IDS (ids 0-based, e.g. 0-11,24)",
                   "all|in_image[:MARGIN_PX]|points:IDS");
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

StatusOr<Shard> ParseShard(const std::string& text) {
  if (text.empty()) return Shard{};
  StatusOr<Shard> shard = Shard::Parse(text);
  if (!shard.ok()) return shard.status().WithContext("--shard");
  return shard;
}

std::string ShardCsv(std::string csv, const Shard& shard) {
  if (shard.index > 0) csv.erase(0, csv.find('\n') + 1);
  return csv;
}

StatusOr<int> ResolveThreads(int threads) {
  if (threads < 0 || threads > kMaxThreads) {
    return Status::Error("--threads: 0 (every core) to " + std::to_string(kMaxThreads) + ", got " + std::to_string(threads));
  }
  return ThreadsOrEveryCore(threads);
}

Status FlagError(const Status& status, const std::vector<std::pair<std::string, std::string>>& fields,
                 const std::string& fallback) {
  if (status.ok()) return status;
  const std::string& message = status.message();
  for (const auto& [field, flag] : fields) {
    if (message.rfind(field + ":", 0) == 0) return Status::Error(flag + message.substr(field.size()));
  }
  return status.WithContext(fallback);
}

std::vector<std::string> CommaItems(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) out.push_back(item);
  return out;
}

int Fail(const std::string& command, const std::string& message, int code) {
  std::fprintf(stderr, "p4pcal %s: %s\n", command.c_str(), Printable(message).c_str());
  return code;
}

StatusOr<RigBudgetInput> RigBudgetInputOf(const SystemDesign& design, const std::string& rig_path) {
  if (rig_path.empty()) return p4pcal::RigBudgetInputOf(design);
  StatusOr<RigCalibration> rig = LoadRigFile(rig_path);
  if (!rig.ok()) return rig.status();
  return p4pcal::RigBudgetInputOf(design, &*rig);
}

}  // namespace p4pcal::cli
