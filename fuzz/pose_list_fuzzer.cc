// CMU-Seasons pose files (camera centre) and visuallocalization.net
// submissions (translation): dataset/pose_list_io.h.
#include "dataset/pose_list_io.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::ClearWorkDir();
  const auto path = fuzz::WriteFile("poses.txt", {reinterpret_cast<const char*>(data), size});
  fuzz::ExpectOnlyInputError([&] { ReadPoseList(path, PoseListKind::kCameraCenter); });
  fuzz::ExpectOnlyInputError([&] { ReadPoseList(path, PoseListKind::kTranslation); });
  return 0;
}
