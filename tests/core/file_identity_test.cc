#include "core/file_identity.h"

#include <unistd.h>

#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/input_error.h"
#include "support/temp_dir.h"

namespace proca {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// The message CheckOutputsAreNotInputs throws, or "" if it accepts.
std::string Refusal(const fs::path& out, const fs::path& in) {
  try {
    CheckOutputsAreNotInputs({{out, "--out"}}, {{in, "--map"}});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(FileIdentityTest, AnInputSpelledAnotherWayIsStillTheInput) {
  const testing::TempDir dir;
  const fs::path store = dir.Write("m/map.proca", "store");
  const fs::path other = dir / "m" / ".." / "m" / "map.proca";
  EXPECT_THAT(Refusal(other, store), HasSubstr("--out " + other.string() + " would overwrite --map " + store.string()));
  // Relative to the working directory.
  const fs::path cwd = fs::current_path();
  fs::current_path(dir.path());
  EXPECT_THAT(Refusal("m/map.proca", store), HasSubstr("would overwrite"));
  fs::current_path(cwd);
}

TEST(FileIdentityTest, SymlinksAndHardLinksAreFollowedToTheFile) {
  const testing::TempDir dir;
  const fs::path store = dir.Write("m/map.proca", "store");
  fs::create_symlink(store, dir / "link");
  EXPECT_THAT(Refusal(dir / "link", store), HasSubstr("would overwrite"));
  fs::create_hard_link(store, dir / "hard");
  EXPECT_THAT(Refusal(dir / "hard", store), HasSubstr("would overwrite"));
  // A symlinked folder above the output.
  fs::create_directory_symlink(dir / "m", dir / "mlink");
  EXPECT_THAT(Refusal(dir / "mlink" / "map.proca", store), HasSubstr("would overwrite"));
  // A dangling symlink is followed to where the write would create a file:
  // inside an input folder.
  fs::create_directories(dir / "index");
  fs::create_symlink(dir / "index" / "new.txt", dir / "dangling");
  EXPECT_THAT(Refusal(dir / "dangling", dir / "index"), HasSubstr("lies inside --map"));
}

TEST(FileIdentityTest, FoldersProtectWhatIsInThemAndWhatHoldsThem) {
  const testing::TempDir dir;
  const fs::path image = dir.Write("images/a.jpg", "jpeg");
  // Inside an input folder, existing or new.
  EXPECT_THAT(Refusal(dir / "images" / "new.txt", dir / "images"), HasSubstr("lies inside"));
  EXPECT_THAT(Refusal(image, dir / "images"), HasSubstr("lies inside"));
  EXPECT_THAT(Refusal(dir / "images" / "sub" / "deeper.txt", dir / "images"), HasSubstr("lies inside"));
  // A folder output that holds an input (it may be replaced as a whole).
  EXPECT_THAT(Refusal(dir.path(), image), HasSubstr("holds --map"));
  // Beside the input is fine; so is an input that does not exist.
  EXPECT_EQ(Refusal(dir / "images.txt", dir / "images"), "");
  EXPECT_EQ(Refusal(dir / "images2" / "x", dir / "images"), "");
  EXPECT_EQ(Refusal(dir / "poses.txt", dir / "missing.txt"), "");
  EXPECT_TRUE(SameFile(image, dir / "images" / "." / "a.jpg"));
  EXPECT_FALSE(SameFile(image, dir / "missing.txt"));
}

TEST(FileIdentityTest, TwoOutputsThatLandInOnePlaceAreRefused) {
  const testing::TempDir dir;
  const auto refusal = [](const fs::path& a, const fs::path& b) -> std::string {
    try {
      CheckOutputsDiffer({{a, "--out"}, {b, "--descriptors"}});
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  // Not there yet, spelled two ways; through a symlinked folder.
  EXPECT_THAT(refusal(dir / "p.h5", dir / "x" / ".." / "p.h5"), HasSubstr("--out and --descriptors name the same file"));
  fs::create_directories(dir / "real");
  fs::create_directory_symlink(dir / "real", dir / "link");
  EXPECT_THAT(refusal(dir / "real" / "p.txt", dir / "link" / "p.txt"), HasSubstr("the same file"));
  EXPECT_EQ(refusal(dir / "p.txt", dir / "p.h5"), "");
  EXPECT_EQ(refusal(dir / "p.txt", ""), "");  // an option not given
}

}  // namespace
}  // namespace proca
