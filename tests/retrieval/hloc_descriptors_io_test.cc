// hloc's HDF5 global descriptors written and read back.
#include "retrieval/hloc_descriptors_io.h"

#include <algorithm>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

using ::testing::HasSubstr;

TEST(HlocDescriptorsTest, NestedNamesRoundTrip) {
  testing::TempDir dir;
  const std::filesystem::path file = dir.path() / "global-feats.h5";
  const std::vector<NamedDescriptor> written = {
      {"query/img_1_c0_100us.jpg", {0.6f, 0.8f, 0.0f}},
      {"query/img_2_c1_200us.jpg", {0.0f, 0.0f, 1.0f}},
      {"db/img_3_c0_300us.jpg", {1.0f, 0.0f, 0.0f}},
      {"flat.jpg", {0.0f, 1.0f, 0.0f}},
  };
  WriteHlocGlobalDescriptors(file, written);
  const std::vector<NamedDescriptor> read = ReadHlocGlobalDescriptors(file);
  ASSERT_EQ(read.size(), written.size());
  for (const NamedDescriptor& w : written) {
    const auto it = std::find_if(read.begin(), read.end(), [&](const NamedDescriptor& r) { return r.name == w.name; });
    ASSERT_NE(it, read.end()) << w.name;
    EXPECT_EQ(it->descriptor, w.descriptor) << w.name;
  }
}

TEST(HlocDescriptorsTest, BadInputIsRefusedAndLeavesNoFile) {
  testing::TempDir dir;
  const std::filesystem::path file = dir.path() / "g.h5";
  EXPECT_THAT([&] { WriteHlocGlobalDescriptors(file, {{"a.jpg", {1.0f}}, {"a.jpg", {1.0f}}}); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("listed twice")));
  EXPECT_THAT([&] { WriteHlocGlobalDescriptors(file, {{"a.jpg", {1.0f, 0.0f}}, {"b.jpg", {1.0f}}}); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("has 1 values")));
  EXPECT_FALSE(std::filesystem::exists(file));
  std::ofstream(dir.path() / "text.h5") << "not hdf5\n";
  EXPECT_THAT([&] { ReadHlocGlobalDescriptors(dir.path() / "text.h5"); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("text.h5: not an HDF5 file")));
}

}  // namespace
}  // namespace proca
