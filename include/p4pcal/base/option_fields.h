// SPDX-License-Identifier: Apache-2.0
// One table per options struct: each field's name (with its unit last, `pixel_sigma_px`), its
// range, and one line of help. Validate() checks the ranges from it, the CLI makes its flags and
// --help lines from it, and Python its keywords and properties, so that the three cannot drift:
//   the field's name      is Python's keyword and the name in every error message;
//   its CLI flag          is the name with its unit suffix dropped (the help gives the unit) and
//                         '-' for '_': pixel_sigma_px -> --pixel-sigma (FlagOfField);
//   its range             [min, max], and 0 outside it when `zero_means` says what 0 is (off,
//                         estimated, automatic);
//   an error              "NAME: expected MEANING, got VALUE", the same text from the CLI and Python.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "p4pcal/base/error.h"
#include "p4pcal/base/io.h"

namespace p4pcal {

// kSeed: a random seed, any whole number from 0 to kMaxSeed (the CLI reads it as text: an int flag
// would stop at 2^31 - 1).
enum class FieldKind { kBool, kInt, kDouble, kText, kSeed };
inline constexpr uint64_t kMaxSeed = 9223372036854775807ULL;  // 2^63 - 1: a Python int and a YAML int alike

template <typename Options>
struct OptionField {
  const char* name = "";
  FieldKind kind = FieldKind::kBool;
  const char* help = "";  // what it does, with its unit; the default is added from the struct's own
  bool Options::*boolean = nullptr;  // kBool
  int Options::*integer = nullptr;   // kInt
  double Options::*number = nullptr; // kDouble
  uint64_t Options::*seed = nullptr;  // kSeed
  // kText: a value given as text (a model name, a list of names), parsed into the options and
  // formatted back (for --help's default and Python's property).
  Status (*parse)(const std::string& text, Options* options) = nullptr;
  std::string (*format)(const Options& options) = nullptr;
  // kText of an enum: its names (the CLI's choices and completions), or nullptr for free text.
  std::vector<std::string> (*choices)() = nullptr;
  // kInt, kDouble: the closed range, and what 0 means when 0 is allowed outside it (else empty).
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  const char* zero_means = "";
  // The word the CLI takes for 0 (e.g. "auto"), and Python takes None for, or empty.
  const char* zero_word = "";
  const char* meaning = "";      // completes "expected ...": "a finite number >= 1 of sigmas"
  const char* former_name = "";  // a name Python still accepts, with a DeprecationWarning
  const char* placeholder = "";  // how --help names the value (else the CLI's rule by the help's unit)
  bool list = false;  // kText: a comma-separated list (Python takes a sequence of str too)
  // A number's own check instead of the range's message (one shared with other options: the pixel
  // sigma's everywhere), given the value and the field's name.
  Status (*check)(double value, const char* name) = nullptr;

  OptionField WithPlaceholder(const char* p) const { return With(&OptionField::placeholder, p); }
  OptionField WithZeroWord(const char* w) const { return With(&OptionField::zero_word, w); }
  OptionField WithFormerName(const char* n) const { return With(&OptionField::former_name, n); }
  OptionField AsList() const {
    OptionField f = *this;
    f.list = true;
    return f;
  }
  OptionField WithChoices(std::vector<std::string> (*c)()) const {
    OptionField f = *this;
    f.choices = c;
    return f;
  }
  OptionField WithCheck(Status (*c)(double, const char*)) const {
    OptionField f = *this;
    f.check = c;
    return f;
  }
  OptionField With(const char* OptionField::*member, const char* value) const {
    OptionField f = *this;
    f.*member = value;
    return f;
  }

  double Value(const Options& o) const {
    return kind == FieldKind::kDouble ? o.*number : kind == FieldKind::kInt ? o.*integer : (o.*boolean ? 1 : 0);
  }
};

template <typename O>
OptionField<O> BoolField(const char* name, bool O::*member, const char* help) {
  OptionField<O> f;
  f.name = name;
  f.kind = FieldKind::kBool;
  f.boolean = member;
  f.help = help;
  return f;
}

// A number's or an int's row: the range, what 0 means (when allowed outside it), the meaning.
template <typename O>
OptionField<O> RangedField(const char* name, FieldKind kind, double min, double max, const char* zero_means,
                           const char* meaning, const char* help) {
  OptionField<O> f;
  f.name = name;
  f.kind = kind;
  f.min = min;
  f.max = max;
  f.zero_means = zero_means;
  f.meaning = meaning;
  f.help = help;
  return f;
}

template <typename O>
OptionField<O> NumberField(const char* name, double O::*member, double min, double max, const char* zero_means,
                           const char* meaning, const char* help) {
  OptionField<O> f = RangedField<O>(name, FieldKind::kDouble, min, max, zero_means, meaning, help);
  f.number = member;
  return f;
}

template <typename O>
OptionField<O> IntField(const char* name, int O::*member, int min, int max, const char* meaning, const char* help) {
  OptionField<O> f = RangedField<O>(name, FieldKind::kInt, min, max, "", meaning, help);
  f.integer = member;
  return f;
}

template <typename O>
OptionField<O> SeedField(const char* name, uint64_t O::*member, const char* help) {
  OptionField<O> f;
  f.name = name;
  f.kind = FieldKind::kSeed;
  f.seed = member;
  f.min = 0;
  f.max = static_cast<double>(kMaxSeed);
  f.meaning = "a whole number from 0 to 9223372036854775807";
  f.help = help;
  return f;
}

template <typename O>
OptionField<O> TextField(const char* name, Status (*parse)(const std::string&, O*), std::string (*format)(const O&),
                         const char* help) {
  OptionField<O> f;
  f.name = name;
  f.kind = FieldKind::kText;
  f.parse = parse;
  f.format = format;
  f.help = help;
  return f;
}

// The CLI flag of a field: its name without a unit suffix (_px, _mm, _deg, _percent), '-' for '_',
// after "--".
std::string FlagOfField(const std::string& name);
// The unit its name ends in: "px", "mm", "deg", "%", or "" (a count, a factor).
std::string UnitOfField(const std::string& name);

// "NAME: expected MEANING, got VALUE".
Status FieldError(const char* name, const char* meaning, const std::string& got);

// The field's value in its range (numbers), or the error above.
template <typename O>
Status CheckField(const OptionField<O>& f, const O& o) {
  if (f.kind == FieldKind::kSeed) {
    return o.*f.seed <= kMaxSeed ? Status::Ok() : FieldError(f.name, f.meaning, std::to_string(o.*f.seed));
  }
  if (f.kind != FieldKind::kInt && f.kind != FieldKind::kDouble) return Status::Ok();
  const double v = f.Value(o);
  if (f.check != nullptr) return f.check(v, f.name);
  if (v == 0 && *f.zero_means) return Status::Ok();
  if (std::isfinite(v) && v >= f.min && v <= f.max) return Status::Ok();
  // An int as it is (FormatNumber's 6 digits made 2147483647 read 2147480000).
  return FieldError(f.name, f.meaning, f.kind == FieldKind::kInt ? std::to_string(o.*f.integer) : FormatNumber(v, 6));
}

template <typename O>
Status CheckFields(const std::vector<OptionField<O>>& fields, const O& o) {
  for (const OptionField<O>& f : fields) {
    if (Status s = CheckField(f, o); !s.ok()) return s;
  }
  return Status::Ok();
}

// The field of `fields` named `name` (or, when `former` is set, formerly so named), or nullptr.
template <typename O>
const OptionField<O>* FindField(const std::vector<OptionField<O>>& fields, const std::string& name, bool former = false) {
  for (const OptionField<O>& f : fields) {
    if (name == f.name || (former && *f.former_name && name == f.former_name)) return &f;
  }
  return nullptr;
}

// The field's value as text (--help's default; what SetFieldFromText reads back).
template <typename O>
std::string FieldText(const OptionField<O>& f, const O& o) {
  switch (f.kind) {
    case FieldKind::kBool: return o.*f.boolean ? "true" : "false";
    case FieldKind::kInt: return std::to_string(o.*f.integer);
    case FieldKind::kDouble: return o.*f.number == 0 && *f.zero_word ? f.zero_word : FormatNumber(o.*f.number, 6);
    case FieldKind::kText: return f.format(o);
    case FieldKind::kSeed: return std::to_string(o.*f.seed);
  }
  return "";
}

// The number `text` reads as, strictly (no trailing characters), or false.
bool ParseFieldNumber(const std::string& text, double* value);
// The seed `text` reads as: decimal digits only, at most kMaxSeed; or false.
bool ParseFieldSeed(const std::string& text, uint64_t* seed);

// The CLI flag of `fields`' field `name`, with `value` after it when given ("--model opencv8"): how
// advice names an option. A name the table lacks is a contract violation (advice naming a field
// that was renamed).
template <typename O>
std::string OptionFlag(const std::vector<OptionField<O>>& fields, const char* name, const std::string& value = "") {
  if (FindField(fields, name) == nullptr) ContractViolation("no option field named", name);
  return FlagOfField(name) + (value.empty() ? "" : " " + value);
}

// Sets a field from text as the CLI gives it: true/false for a bool, a number (or the field's
// zero_word for 0), or the text a kText field parses. The range is Validate()'s to check.
template <typename O>
Status SetFieldFromText(const OptionField<O>& f, const std::string& text, O* o) {
  if (f.kind == FieldKind::kText) return f.parse(text, o);
  if (f.kind == FieldKind::kSeed) {
    if (!ParseFieldSeed(text, &(o->*f.seed))) return FieldError(f.name, f.meaning, "'" + text + "'");
    return Status::Ok();
  }
  if (f.kind == FieldKind::kBool) {
    if (text != "true" && text != "false") return FieldError(f.name, "true or false", "'" + text + "'");
    o->*f.boolean = text == "true";
    return Status::Ok();
  }
  double v = 0;
  if (!(*f.zero_word && text == f.zero_word) && !ParseFieldNumber(text, &v)) {
    return FieldError(f.name, f.meaning, "'" + text + "'");
  }
  if (f.kind == FieldKind::kInt) {
    if (v != std::floor(v) || std::abs(v) > 1e9) return FieldError(f.name, f.meaning, "'" + text + "'");
    o->*f.integer = static_cast<int>(v);
  } else {
    o->*f.number = v;
  }
  return Status::Ok();
}

}  // namespace p4pcal
