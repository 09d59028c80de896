// Design files: the YAML of docs/config.md, read into a SystemDesign (analysis/design.h), and the
// seed's own design built in.
#pragma once

#include <string>

#include "p4pcal/analysis/design.h"
#include "p4pcal/base/error.h"

namespace p4pcal {

// Parses the YAML text of a design. `source` names it in error messages ("file.yaml").
// Errors are one line naming the key, e.g. "file.yaml: camera.focal_length_mm: missing".
StatusOr<SystemDesign> ParseSystemDesign(const std::string& yaml_text, const std::string& source);
StatusOr<SystemDesign> LoadSystemDesign(const std::string& path);

// The seed's Tables 1 and 2 (the text of data/zhu2018_table1.yaml, built in).
const std::string& SeedDesignYaml();
SystemDesign SeedDesign();

}  // namespace p4pcal
