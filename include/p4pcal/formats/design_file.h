// SPDX-License-Identifier: Apache-2.0
// Design files: the YAML of docs/config.md, read into a SystemDesign (analysis/design.h), the
// seed's own design built in, and a file's text with some of its keys set (the designs that
// `p4pcal design` searches, analysis/design_search.h).
#pragma once

#include <string>
#include <vector>

#include "p4pcal/analysis/design.h"
#include "p4pcal/analysis/design_search.h"
#include "p4pcal/base/error.h"

namespace p4pcal {

// Parses the YAML text of a design. `source` names it in error messages ("file.yaml").
// Errors are one line naming the key, e.g. "file.yaml: camera.focal_length_mm: missing".
StatusOr<SystemDesign> ParseSystemDesign(const std::string& yaml_text, const std::string& source);
StatusOr<SystemDesign> LoadSystemDesign(const std::string& path);

// The design text with each of `keys` set to its value (up to 12 significant digits; an integer
// as one). A key is the file's own: dot-separated map keys, [i] for a list's entry, e.g.
// target.side_mm, target.cols, nominal.translation_mm[2], errors.image_noise_px. Its parent must
// be in the file; the key itself may be new (then ParseSystemDesign says whether it is known).
// Comments are not kept. Errors name the source and key: "base.yaml: vary: target.sid_mm: ...".
StatusOr<std::string> SetDesignValues(const std::string& yaml_text, const std::string& source,
                                      const std::vector<std::string>& keys, const std::vector<double>& values);
// SearchDesigns' builder over a design text: SetDesignValues, then ParseSystemDesign (the errors
// name the values, "base.yaml with target.cols = 1: ...").
DesignBuilder DesignTextBuilder(std::string yaml_text, std::string source, std::vector<std::string> keys);

// The seed's Tables 1 and 2 (the text of data/zhu2018_table1.yaml, built in).
const std::string& SeedDesignYaml();
SystemDesign SeedDesign();

}  // namespace p4pcal
