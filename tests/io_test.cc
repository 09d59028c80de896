#include "p4pcal/io.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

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

}  // namespace
}  // namespace p4pcal
