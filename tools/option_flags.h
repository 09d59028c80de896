// SPDX-License-Identifier: Apache-2.0
// An options struct's flags, made from its field table (p4pcal/base/option_fields.h): each field's
// flag is FlagOfField(name), its help the table's, bound to the struct's member. Text fields (and
// numbers with a zero word such as "auto") are read into buffers and applied after Parse.
#pragma once

#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "cli.h"
#include "p4pcal/base/error.h"
#include "p4pcal/base/option_fields.h"

namespace p4pcal::cli {

template <typename O>
struct OptionFlags {
  std::deque<std::pair<const OptionField<O>*, std::string>> text;  // fields read as text, and their text
};

// Adds a flag for every field of `fields` but those named in `skip`, bound to *options (whose
// values are the defaults --help shows).
template <typename O>
void AddOptionFlags(FlagParser* flags, const std::vector<OptionField<O>>& fields, O* options, OptionFlags<O>* bound,
                    const std::vector<std::string>& skip = {}) {
  for (const OptionField<O>& f : fields) {
    bool skipped = false;
    for (const std::string& name : skip) skipped = skipped || name == f.name;
    if (skipped) continue;
    const std::string flag = FlagOfField(f.name).substr(2);
    if (f.kind == FieldKind::kText || f.kind == FieldKind::kSeed || *f.zero_word) {
      bound->text.emplace_back(&f, FieldText(f, *options));
      if (f.choices != nullptr) {
        flags->AddChoice(flag, &bound->text.back().second, f.choices(), f.help);
      } else {
        flags->AddString(flag, &bound->text.back().second, f.help, f.placeholder);
      }
    } else if (f.kind == FieldKind::kBool) {
      flags->AddBool(flag, &(options->*f.boolean), f.help);
    } else if (f.kind == FieldKind::kInt) {
      flags->AddInt(flag, &(options->*f.integer), f.help, f.placeholder);
    } else {
      flags->AddDouble(flag, &(options->*f.number), f.help, f.placeholder);
    }
  }
}

// The text-bound fields' values into *options (each default parses back to itself).
template <typename O>
Status ApplyOptionFlags(const OptionFlags<O>& bound, O* options) {
  for (const auto& [field, text] : bound.text) {
    if (Status s = SetFieldFromText(*field, text, options); !s.ok()) return s;
  }
  return Status::Ok();
}

// The options as the flags left them: `given` (the struct the flags bound), its text-bound fields
// applied, then Validate() (the message Python gives for the same value).
template <typename O>
Status OptionsOfFlags(const O& given, const OptionFlags<O>& bound, O* options) {
  *options = given;
  if (Status s = ApplyOptionFlags(bound, options); !s.ok()) return s;
  return options->Validate();
}

}  // namespace p4pcal::cli
