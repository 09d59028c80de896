// SPDX-License-Identifier: Apache-2.0
// A small flag parser for the p4pcal subcommands: each subcommand owns its flags (no global
// registry, so two subcommands may both have --config), and --help lists them with units.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "p4pcal/base/shard.h"
#include "p4pcal/analysis/design.h"
#include "p4pcal/analysis/rig_budget.h"
#include "p4pcal/base/error.h"
#include "p4pcal/vision/detect.h"
#include "terminal.h"

namespace p4pcal::cli {

// Exit codes every subcommand uses.
inline constexpr int kExitOk = 0;       // success (for batches: at least one item succeeded)
inline constexpr int kExitFailure = 1;  // bad input file, no result, nothing succeeded
inline constexpr int kExitUsage = 2;    // bad flags or arguments
inline constexpr int kExitRequirementNotMet = 3;  // a result, but not the precision asked for

// The names of an enum's values 0 .. `last` by its library Name function: the values of --model,
// --detector, --estimator and --noise-model (AddChoice), as the library spells them.
template <typename Enum>
std::vector<std::string> EnumNames(const char* (*name)(Enum), Enum last) {
  std::vector<std::string> names;
  for (int i = 0; i <= static_cast<int>(last); ++i) names.push_back(name(static_cast<Enum>(i)));
  return names;
}

// The target spec grammar of --target (formats/target_spec.h, ParseTargetSpec), for help texts.
inline constexpr const char* kTargetSpecHelp =
    "checkerboard:COLSxROWS:PITCH_MM (inner corners), circles:COLSxROWS:PITCH_MM, "
    "acircles:COLSxROWS:PITCH_MM (OpenCV asymmetric grid), square:SIDE_MM[:MARKER_DIAMETER_MM] "
    "(these four must be seen whole), charuco:COLSxROWS:SQUARE_MM:MARKER_MM:DICT[:legacy] (squares across "
    "and down, e.g. charuco:5x7:40:20:DICT_6X6_250), aprilgrid:COLSxROWS:TAG_MM:SPACING_RATIO (Kalibr's; "
    "these two may be seen in part), a YAML file with a target: map, or a Kalibr target YAML";

class FlagParser {
 public:
  FlagParser(std::string command, std::string summary);

  // Each flag binds to a variable that holds its default; `help` says what and in which unit. The
  // help's value placeholder names the kind of value: a help text that starts with one (an
  // upper-case token such as AZ,PITCH,ROLL[,TX,TY,TZ]) gives it; else SPEC (a target), PATH
  // (images), DIR or FILE for strings, PX, MM, DEG or PERCENT for numbers by the unit the help
  // names (else X), N for integers.
  // `placeholder`, when given, names the value in the help instead.
  void AddString(const std::string& name, std::string* value, const std::string& help,
                 const std::string& placeholder = "");
  // A flag that may be given more than once: each value appended, in order.
  void AddStrings(const std::string& name, std::vector<std::string>* values, const std::string& help,
                  const std::string& placeholder);
  void AddInt(const std::string& name, int* value, const std::string& help, const std::string& placeholder = "");
  void AddDouble(const std::string& name, double* value, const std::string& help,
                 const std::string& placeholder = "");
  void AddBool(const std::string& name, bool* value, const std::string& help);
  // A string that must be one of `choices` (the placeholder lists them; shell completion offers them),
  // or one of them followed by a colon and parameters the command parses. `per_name`: also a list
  // NAME=CHOICE,NAME=CHOICE (one item may omit NAME=), which the command splits (a rig's cameras).
  void AddChoice(const std::string& name, std::string* value, const std::vector<std::string>& choices,
                 const std::string& help, bool per_name = false);

  // Parses --name=value, --name value and (bools) --name / --noname. Positional arguments go
  // to `positional` when given, else are errors. Sets help_requested() on --help, -h or
  // --version.
  Status Parse(const std::vector<std::string>& args, std::vector<std::string>* positional = nullptr);
  bool help_requested() const { return help_requested_; }
  // Prints the help (or, for --version, "p4pcal <command> <version>") on stdout; returns kExitOk.
  int PrintHelp() const;
  bool WasSet(const std::string& name) const;
  std::string Help() const;

 private:
  enum class Kind { kString, kStrings, kInt, kDouble, kBool };
  struct Flag {
    std::string name;
    Kind kind;
    void* value;
    std::string help;
    std::string default_text;
    bool set = false;
    std::vector<std::string> choices;  // AddChoice's
    bool per_name = false;             // AddChoice's
    std::string placeholder;           // given; else derived
  };
  static std::string Placeholder(const Flag& flag);
  // The flag name nearest to `name` by edit distance, when it is near enough to be a typo; else empty.
  std::string Nearest(const std::string& name) const;
  Flag* Find(const std::string& name);
  Status Assign(Flag* flag, const std::string& text);

  std::string command_;
  std::string summary_;
  std::vector<Flag> flags_;
  bool help_requested_ = false;
  bool version_requested_ = false;
};

// An options struct's failed Validate, whose message starts with the field at fault
// ("samples: 1 to 10^7"), with the field named as the user typed it ("--samples: 1 to 10^7");
// `fields` pairs each field with its flag. A message that names none of them gets `fallback` as
// context (the flags that could be at fault).
Status FlagError(const Status& status, const std::vector<std::pair<std::string, std::string>>& fields,
                 const std::string& fallback);

// The one of `names` that `name` is a typo of (at most 2 edits, under a third of its letters),
// or "": "did you mean ...?" for flags and commands.
std::string NearestName(const std::string& name, const std::vector<std::string>& names);

// The items of a flag's comma-separated list (--lengths A-B,C-D; --model left=kb4,right=opencv5).
std::vector<std::string> CommaItems(const std::string& text);

// Prints "p4pcal <command>: <message>" (Printable) on stderr and returns `code`.
int Fail(const std::string& command, const std::string& message, int code);

// --threads: 0 (every flag's default) is every core; 1 to 256 as given. Every command's numbers
// are the same at any count (the batches keep their input order, the Monte Carlo seeds each trial
// by its index, and calibrate's solve runs on one thread).
inline constexpr const char* kThreadsHelp = "worker threads, 0: every core (the results do not depend on it)";
StatusOr<int> ResolveThreads(int threads);

// --shard K/N: the K-th of N contiguous, nearly equal blocks of a batch's inputs in their order, so
// that the outputs of shards 1..N, concatenated, are the unsharded output (a scheduler without
// Python, e.g. a Slurm array or GNU parallel, runs one shard per task).
// --shard K/N (base/shard.h): the whole batch without it.
StatusOr<Shard> ParseShard(const std::string& text);
// A CSV of `shard`'s share: its header only in share 1, so that `cat` of the shares is the whole.
std::string ShardCsv(std::string csv, const Shard& shard);
inline constexpr const char* kShardHelp =
    "K/N: process the K-th of N contiguous shares of the inputs (their order as without it); the CSVs of "
    "shards 1..N concatenate to the unsharded one (shards 2..N write no header line)";

// --config, --estimators and --visibility of the commands that study a design (budget, simulate).
struct DesignFlags {
  std::string config, estimators, visibility;
};
void AddDesignFlags(FlagParser* flags, DesignFlags* values);

// The design of --config (the built-in seed design without it), with the estimators of
// --estimators and the visibility of --visibility when those flags are set. On error *exit_code
// says usage (an empty --config, a bad estimator list or visibility) or failure (a file that
// cannot be read, a visibility naming a point the target does not have).
StatusOr<SystemDesign> DesignFromFlags(const FlagParser& flags, const DesignFlags& values, int* exit_code);

// The rig whose point budget budget and simulate give (rig_budget.h): the design's rig: section, or
// --rig's rig file (loaded) when given.
StatusOr<RigBudgetInput> RigBudgetInputOf(const SystemDesign& design, const std::string& rig_path);
}  // namespace p4pcal::cli
