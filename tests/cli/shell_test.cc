// SPDX-License-Identifier: Apache-2.0
// The tool as a shell user meets it: --version, man pages, bash completion, and progress that
// shows on a terminal and stays out of pipes and files.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <string>

#include "p4pcal/base/io.h"
#include "p4pcal/base/version.h"
#include "test_cli.h"

namespace {

using p4pcal::testing::P4pcal;
using p4pcal::testing::RunResult;
using p4pcal::testing::Shell;

const std::string kCommands[] = {"budget", "simulate", "calibrate", "pose", "render", "compare-targets", "design", "next-view"};

TEST(CliShell, VersionEverywhereIsTheLibrarys) {
  const std::string version = p4pcal::Version();
  EXPECT_TRUE(std::regex_match(version, std::regex("[0-9]+\\.[0-9]+\\.[0-9]+"))) << version;
  EXPECT_EQ(std::to_string(p4pcal::VersionMajor()) + "." + std::to_string(p4pcal::VersionMinor()) + "." +
                std::to_string(p4pcal::VersionPatch()),
            version);
  // The one number in CMakeLists.txt.
  const std::string cmake = p4pcal::ReadFile(std::string(P4PCAL_SOURCE_DIR) + "/CMakeLists.txt").value();
  EXPECT_NE(cmake.find("project(p4pcal VERSION " + version + " "), std::string::npos);
  for (const char* flag : {"--version", "-V"}) {
    const RunResult r = P4pcal(flag);
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.output, "p4pcal " + version + "\n");
  }
  EXPECT_NE(P4pcal("--help").output.find("p4pcal " + version), std::string::npos);
  for (const std::string& command : kCommands) {
    const RunResult v = P4pcal(command + " --version");
    EXPECT_EQ(v.exit_code, 0) << command;
    EXPECT_EQ(v.output, "p4pcal " + command + " " + version + "\n");
    const RunResult h = P4pcal(command + " --help");
    EXPECT_EQ(h.exit_code, 0) << command;
    EXPECT_NE(h.output.find("--version"), std::string::npos) << command;
    EXPECT_NE(h.output.find("\np4pcal " + version + "\n"), std::string::npos) << command;
  }
}

// A gzipped man page's text (the pages are built and installed gzipped, Debian policy 12.1).
std::string ManPage(const std::filesystem::path& path) {
  const RunResult r = Shell("gzip -dc " + path.string());
  EXPECT_EQ(r.exit_code, 0) << path;
  return r.output;
}

TEST(CliShell, ManPagesCoverEveryCommandAndFlag) {
  const std::filesystem::path man = std::filesystem::path(P4PCAL_BINARY).parent_path() / "man";
  if (!std::filesystem::exists(man / "p4pcal.1.gz")) GTEST_SKIP() << "help2man was not found at configure time";
  const std::string main_page = ManPage(man / "p4pcal.1.gz");
  EXPECT_NE(main_page.find(".TH P4PCAL "), std::string::npos);
  // SEE ALSO: the other pages and the installed documentation.
  EXPECT_NE(main_page.find(".BR p4pcal-pose (1)"), std::string::npos) << main_page;
  EXPECT_NE(main_page.find("/usr/share/doc/p4pcal"), std::string::npos);
  for (const std::string& command : kCommands) {
    const std::string page = ManPage(man / ("p4pcal-" + command + ".1.gz"));
    EXPECT_NE(main_page.find(command), std::string::npos) << command;
    EXPECT_NE(page.find("p4pcal-" + command + " \\-"), std::string::npos) << command;
    // Every flag of the command's --help is on its page (roff escapes '-' as '\-').
    const std::string help = P4pcal(command + " --help").output;
    const std::regex flag("\n  --([a-z0-9-]+)");
    int flags = 0;
    for (std::sregex_iterator it(help.begin(), help.end(), flag), end; it != end; ++it, ++flags) {
      const std::string name = std::regex_replace((*it)[1].str(), std::regex("-"), "\\-");
      EXPECT_NE(page.find("\\-\\-" + name), std::string::npos) << command << " --" << (*it)[1];
    }
    EXPECT_GT(flags, 2) << command;
  }
}

// Completes `words` (the last one being completed) with tools/shell/p4pcal.bash in bash.
std::string Complete(const std::string& words) {
  const std::string script = std::string(P4PCAL_SOURCE_DIR) + "/tools/shell/p4pcal.bash";
  const RunResult r = Shell("bash -c 'source " + script + " && COMP_WORDS=(" + words +
                            ") && COMP_CWORD=$((${#COMP_WORDS[@]} - 1)) && _p4pcal && printf \"%s\\n\" \"${COMPREPLY[@]}\"'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return r.output;
}

TEST(CliShell, BashCompletesCommandsAndFlags) {
  const std::string tool = P4PCAL_BINARY;
  const std::string commands = Complete(tool + " \"\"");
  for (const std::string& command : kCommands) EXPECT_NE(commands.find(command + "\n"), std::string::npos) << commands;
  EXPECT_EQ(Complete(tool + " cal"), "calibrate\n");
  const std::string pose_flags = Complete(tool + " pose --ca");
  EXPECT_EQ(pose_flags, "--camera\n");
  const std::string calibrate_flags = Complete(tool + " calibrate --");
  for (const char* flag : {"--model", "--fix-aspect-ratio", "--outlier-sigma", "--report", "--help", "--version"}) {
    EXPECT_NE(calibrate_flags.find(flag + std::string("\n")), std::string::npos) << flag << "\n" << calibrate_flags;
  }
}

// The values of an enumerated flag, not file names (issue 22: --model, --estimator, --detector and
// --noise-model offered files); a flag that takes a file still gets files.
TEST(CliShell, BashCompletesEnumeratedValues) {
  const std::string tool = P4PCAL_BINARY;
  EXPECT_EQ(Complete(tool + " calibrate --model \"\""), "pinhole\nopencv4\nopencv5\nopencv8\nkb4\nds\nsplined\nfisheye\nauto\n");
  EXPECT_EQ(Complete(tool + " calibrate --model open"), "opencv4\nopencv5\nopencv8\n");
  EXPECT_EQ(Complete(tool + " pose --estimator \"\""), "paper\nclosed_form\nrefined\n");
  EXPECT_EQ(Complete(tool + " detect --detector s"), "sb\n");
  EXPECT_EQ(Complete(tool + " simulate --noise-model=u"), "--noise-model=uniform\n");
  EXPECT_EQ(Complete(tool + " simulate --noise-model = u"), "uniform\n");  // as bash splits it at the =
  EXPECT_EQ(Complete(tool + " next-view --objective \"\""), "worst\nmean\npose\n");
  const std::string files = Complete(tool + " calibrate --output " + std::string(P4PCAL_SOURCE_DIR) + "/READ");
  EXPECT_NE(files.find("README.md"), std::string::npos) << files;
}

TEST(CliShell, ProgressOnATerminalOnly) {
  const std::string data = std::string(P4PCAL_SOURCE_DIR) + "/data/opencv-chessboard-9x6-left";
  const std::string pose = std::string(P4PCAL_BINARY) + " pose --camera " + data + "/camera.yaml --target checkerboard:9x6:25 --images " + data;
  // Not a terminal (a pipe): stderr carries no progress.
  const RunResult piped = Shell(pose + " >/dev/null");
  EXPECT_EQ(piped.exit_code, 0);
  EXPECT_EQ(piped.output, "");
  // On a terminal (script(1) gives the command a pseudo-terminal): count, rate, and a final line.
  const RunResult terminal = Shell("script -qec '" + pose + " >/dev/null' /dev/null");
  EXPECT_EQ(terminal.exit_code, 0) << terminal.output;
  EXPECT_TRUE(std::regex_search(terminal.output, std::regex("p4pcal pose: 13 / 13 images, [0-9.e+]+ images/s")))
      << terminal.output;
  // simulate: trials done, rate and time left while running.
  const RunResult simulate = Shell("script -qec '" + std::string(P4PCAL_BINARY) +
                                   " simulate --trials 20000 --estimators closed_form >/dev/null' /dev/null");
  EXPECT_EQ(simulate.exit_code, 0) << simulate.output;
  EXPECT_TRUE(std::regex_search(simulate.output, std::regex("p4pcal simulate: [0-9]+ / 540027 trials, [0-9.e+]+ trials/s")))
      << simulate.output;
}

}  // namespace
