// What `proca export` writes, read back: a kapture trajectory with its
// records and a pose list (mapping/map_export.h). Input: trajectories.txt,
// "====" line, records_camera.txt, "====" line, a pose list.
#include "fuzz/fuzz_input.h"
#include "mapping/map_export.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::ClearWorkDir();
  const auto parts = fuzz::SplitParts(data, size, 3);
  fuzz::WriteFile("kapture/sensors/trajectories.txt", parts[0]);
  fuzz::WriteFile("kapture/sensors/records_camera.txt", parts[1]);
  const auto list = fuzz::WriteFile("list/reference.txt", parts[2]);
  fuzz::ExpectOnlyInputError([&] { ReadKaptureImagePoses(fuzz::WorkDir() / "kapture"); });
  fuzz::ExpectOnlyInputError([&] { ReadPoseList(list); });
  return 0;
}
