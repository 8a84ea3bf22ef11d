// The re-ranking map file: rows of half floats, each checked alone.
#include "retrieval/rerank_map_store.h"

#include <cmath>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

std::vector<float> Row(int r, int cols) {
  std::vector<float> v(cols);
  for (int k = 0; k < cols; ++k) v[k] = std::sin(0.37f * (r * cols + k));  // in [-1, 1], as unit columns' entries
  return v;
}

TEST(RerankMapStoreTest, RowsComeBackToHalfPrecisionInAnyOrder) {
  testing::TempDir dir;
  const fs::path file = dir / "maps.f16";
  RerankMapWriter w(file, 3, 100);
  for (int r = 0; r < 3; ++r) w.Append(Row(r, 100));
  w.Finish();
  const RerankMapStore store(file);
  EXPECT_EQ(store.rows(), 3u);
  EXPECT_EQ(store.cols(), 100u);
  for (int r : {2, 0, 1}) {
    const std::vector<float> got = store.Row(r), want = Row(r, 100);
    for (int k = 0; k < 100; ++k) EXPECT_NEAR(got[k], want[k], 1e-3) << r << " " << k;  // 11 bits of mantissa
  }
  EXPECT_THAT([&] { store.Row(3); }, ThrowsMessage<InputError>(HasSubstr("has 3 re-ranking maps, row 3")));
}

TEST(RerankMapStoreTest, WrongRowsCorruptionAndTruncationAreErrorsNamingTheFile) {
  testing::TempDir dir;
  const fs::path file = dir / "maps.f16";
  {
    RerankMapWriter w(file, 2, 10);
    EXPECT_THAT([&] { w.Append(Row(0, 9)); }, ThrowsMessage<InputError>(HasSubstr("of 9 floats as row 0 of 2 x 10")));
    w.Append(Row(0, 10));
    EXPECT_THAT([&] { w.Finish(); }, ThrowsMessage<InputError>(HasSubstr("after 1 of 2 rows")));
  }
  {
    RerankMapWriter w(file, 2, 10);
    w.Append(Row(0, 10));
    w.Append(Row(1, 10));
    w.Finish();
  }
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    const std::streamoff inside = 24 + 28 + 3;  // header, row 0, into row 1's halves
    f.seekg(inside);
    const char c = static_cast<char>(f.get());
    f.seekp(inside);
    f.put(static_cast<char>(c ^ 0x5a));
  }
  const RerankMapStore store(file);
  EXPECT_EQ(store.Row(0).size(), 10u);
  EXPECT_THAT([&] { store.Row(1); }, ThrowsMessage<InputError>(HasSubstr("maps.f16: re-ranking map 1: checksum")));
  fs::resize_file(file, fs::file_size(file) - 1);
  EXPECT_THAT([&] { RerankMapStore{file}; }, ThrowsMessage<InputError>(HasSubstr("maps.f16: truncated")));
  std::ofstream(file) << "not a store at all, but long enough";
  EXPECT_THAT([&] { RerankMapStore{file}; }, ThrowsMessage<InputError>(HasSubstr("not a proca re-ranking map file")));
  EXPECT_THAT([&] { RerankMapStore{dir / "none.f16"}; }, ThrowsMessage<InputError>(HasSubstr("cannot open")));
}

}  // namespace
}  // namespace proca
