// SPDX-License-Identifier: Apache-2.0
#include "p4pcal/base/io.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace p4pcal {
namespace {

std::filesystem::path TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("p4pcal_io_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(Io, AtomicWriteReplacesWholeFile) {
  const auto dir = TempDir("replace");
  const std::string path = (dir / "out.csv").string();
  ASSERT_TRUE(WriteFileAtomically(path, "old\n").ok());
  ASSERT_TRUE(WriteFileAtomically(path, "new,contents\n").ok());
  EXPECT_EQ(ReadFile(path).value(), "new,contents\n");
  // No temporary file left behind.
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
}

TEST(Io, FailedWriteNamesThePathAndLeavesNothing) {
  const Status s = WriteFileAtomically("/nonexistent-dir/out.csv", "x");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/nonexistent-dir/out.csv"), std::string::npos);
  // Renaming over a directory fails; the directory and its contents are untouched.
  const auto dir = TempDir("over_dir");
  std::filesystem::create_directories(dir / "target" / "inner");
  EXPECT_FALSE(WriteFileAtomically((dir / "target").string(), "x").ok());
  EXPECT_TRUE(std::filesystem::is_directory(dir / "target" / "inner"));
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
}

TEST(Io, NumbersRoundTrip) {
  for (double v : {0.0, 1.0, -0.1, 1.0 / 3.0, 6363.636363636364, 1e-300, -2.5e17}) {
    EXPECT_EQ(std::strtod(FormatNumber(v).c_str(), nullptr), v) << FormatNumber(v);
  }
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(30), "30");
}

TEST(Io, CsvFieldsAreQuotedWhenNeeded) {
  EXPECT_EQ(CsvField("plain"), "plain");
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
}

// Issue 8, section 3: the writer went around symbolic links, replaced devices and reset modes.
TEST(Io, WritesThroughLinksKeepsModesAndNeverReplacesDevices) {
  const auto dir = TempDir("links");
  const std::string real = (dir / "real.csv").string(), link = (dir / "link.csv").string();
  ASSERT_TRUE(WriteFileAtomically(real, "old\n").ok());
  std::filesystem::create_symlink("real.csv", link);
  ASSERT_TRUE(WriteFileAtomically(link, "new\n").ok());
  EXPECT_TRUE(std::filesystem::is_symlink(link));
  EXPECT_EQ(ReadFile(real).value(), "new\n");
  // A dangling link creates its target.
  std::filesystem::create_symlink("later.csv", dir / "dangling.csv");
  ASSERT_TRUE(WriteFileAtomically((dir / "dangling.csv").string(), "x").ok());
  EXPECT_EQ(ReadFile((dir / "later.csv").string()).value(), "x");
  // The mode of an existing file is kept.
  std::filesystem::permissions(real, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  ASSERT_TRUE(WriteFileAtomically(real, "again\n").ok());
  EXPECT_EQ(std::filesystem::status(real).permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  // A character device is written in place, not replaced by a regular file.
  ASSERT_TRUE(WriteFileAtomically("/dev/null", "discarded").ok());
  EXPECT_TRUE(std::filesystem::is_character_file("/dev/null"));
  // A FIFO nobody reads is refused as an output without blocking, and refused as an input; with
  // a reader (/dev/stdout of a pipeline) it is written in place (issue 16: `--csv /dev/stdout |`
  // tried to create a file named "pipe:[...]").
  const std::string fifo = (dir / "fifo").string();
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(WriteFileAtomically(fifo, "x").message().find("a pipe with no reader"), std::string::npos);
  EXPECT_NE(ReadFile(fifo).status().message().find("not a regular file"), std::string::npos);
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  ASSERT_GE(reader, 0);
  ASSERT_TRUE(WriteFileAtomically(fifo, "through").ok());
  char got[16] = {};
  EXPECT_EQ(::read(reader, got, sizeof(got)), 7);
  EXPECT_STREQ(got, "through");
  ::close(reader);
  EXPECT_TRUE(std::filesystem::is_fifo(fifo));
  EXPECT_NE(ReadFile("/dev/zero").status().message().find("not a regular file"), std::string::npos);
  // Inputs have a size cap.
  ASSERT_TRUE(WriteFileAtomically((dir / "big").string(), std::string(2000, 'x')).ok());
  EXPECT_NE(ReadFile((dir / "big").string(), 1000).status().message().find("more than the limit"), std::string::npos);
  EXPECT_TRUE(CheckOutputPath("/dev/stdout").ok());
  EXPECT_FALSE(CheckOutputPath((dir / "nodir" / "x").string()).ok());
  EXPECT_FALSE(CheckOutputPath(dir.string()).ok());
}

// A set of files: when one cannot be written, none is replaced.
TEST(Io, FileSetsAreWrittenAllOrNothing) {
  const auto dir = TempDir("sets");
  const std::string a = (dir / "a.csv").string();
  ASSERT_TRUE(WriteFileAtomically(a, "before\n").ok());
  EXPECT_FALSE(WriteFilesAtomically({{a, "after\n"}, {"/nonexistent/b.csv", "x"}}).ok());
  EXPECT_EQ(ReadFile(a).value(), "before\n");
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
}

}  // namespace
}  // namespace p4pcal
