// hloc's pairs files read and written.
#include "dataset/retrieval_pairs_io.h"

#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

using ::testing::HasSubstr;

TEST(RetrievalPairsTest, EachQuerysReferencesKeepTheFilesOrder) {
  testing::TempDir dir;
  const std::filesystem::path file = dir.path() / "pairs.txt";
  const std::string text = RetrievalPairsText(
      {{"query/q1.jpg", "db/b.jpg"}, {"query/q1.jpg", "db/a.jpg"}, {"query/q2.jpg", "db/a.jpg"}});
  EXPECT_EQ(text, "query/q1.jpg db/b.jpg\nquery/q1.jpg db/a.jpg\nquery/q2.jpg db/a.jpg\n");
  std::ofstream(file) << text;
  const auto pairs = ReadRetrievalPairs(file);
  ASSERT_EQ(pairs.size(), 2u);
  ASSERT_EQ(pairs.at("query/q1.jpg").size(), 2u);
  EXPECT_EQ(pairs.at("query/q1.jpg")[0].name, "db/b.jpg");
  EXPECT_EQ(pairs.at("query/q1.jpg")[1].name, "db/a.jpg");
  EXPECT_EQ(pairs.at("query/q1.jpg")[1].line, 2u);
}

TEST(RetrievalPairsTest, MalformedLinesAreNamed) {
  testing::TempDir dir;
  const std::filesystem::path file = dir.path() / "pairs.txt";
  std::ofstream(file) << "q.jpg a.jpg\nq.jpg\n";
  EXPECT_THAT([&] { ReadRetrievalPairs(file); }, ::testing::ThrowsMessage<InputError>(HasSubstr("pairs.txt:2:")));
  std::ofstream(file) << "q.jpg a.jpg\nq.jpg a.jpg\n";
  EXPECT_THAT([&] { ReadRetrievalPairs(file); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("pairs.txt:2: the pair q.jpg a.jpg is listed twice")));
  EXPECT_THAT([] { RetrievalPairsText({{"a b.jpg", "c.jpg"}}); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("whitespace")));
}

}  // namespace
}  // namespace proca
