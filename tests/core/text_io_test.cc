#include "core/text_io.h"

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "core/input_error.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

std::string ReadAll(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(FormatDoubleTest, ShortestTextThatRoundTrips) {
  EXPECT_EQ(FormatDouble(0.1), "0.1");
  EXPECT_EQ(FormatDouble(-227.145), "-227.145");
  EXPECT_EQ(FormatDouble(1.0), "1");
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0, 1e3);
  for (int i = 0; i < 1000; ++i) {
    const double v = g(rng);
    EXPECT_EQ(std::stod(FormatDouble(v)), v);
  }
}

TEST(AtomicFileWriterTest, CommitReplacesTheFileAndLeavesNoTemporary) {
  testing::TempDir dir;
  const auto path = dir.Write("out.txt", "old\n");
  WriteFileAtomically(path, "new\n");
  EXPECT_EQ(ReadAll(path), "new\n");
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);
}

TEST(AtomicFileWriterTest, WithoutCommitTheOldFileStays) {
  testing::TempDir dir;
  const auto path = dir.Write("out.txt", "old\n");
  {
    AtomicFileWriter writer(path);
    writer.Stream() << "half a file";
  }  // e.g. an exception unwound past the writer
  EXPECT_EQ(ReadAll(path), "old\n");
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);
}

TEST(AtomicFileWriterTest, UnwritableFolderIsAnError) {
  EXPECT_THROW(WriteFileAtomically("/nonexistent-folder/out.txt", "x"), InputError);
}

TEST(TextRecordReaderTest, SkipsCommentsAndBlankLinesAndCountsLines) {
  testing::TempDir dir;
  const auto path = dir.Write("t.txt", "# c\n\n  a b  c\n\t\n#x\nd\n");
  TextRecordReader r(path);
  ASSERT_TRUE(r.Next());
  EXPECT_EQ(r.LineNumber(), 3u);
  EXPECT_EQ(r.NumFields(), 3u);
  EXPECT_EQ(r.Field(2), "c");
  ASSERT_TRUE(r.Next());
  EXPECT_EQ(r.LineNumber(), 6u);
  EXPECT_EQ(r.Field(0), "d");
  EXPECT_FALSE(r.Next());
}

TEST(TextRecordReaderTest, DirectoryIsNotATextFile) {
  testing::TempDir dir;
  EXPECT_THROW(TextRecordReader r(dir.path()), InputError);
}

}  // namespace
}  // namespace proca
