// SPDX-License-Identifier: Apache-2.0
// The version of p4pcal, from the one number in CMakeLists.txt (project(p4pcal VERSION ...)),
// which the tool (`p4pcal --version`), the Python module (`p4pcal.__version__`), the CMake and
// pkg-config packages and the Debian package all carry.
#pragma once

namespace p4pcal {

// "MAJOR.MINOR.PATCH", e.g. "0.2.0".
const char* Version();
int VersionMajor();
int VersionMinor();
int VersionPatch();

}  // namespace p4pcal
