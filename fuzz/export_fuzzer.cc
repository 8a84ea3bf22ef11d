// What `proca export` writes, read back: a kapture trajectory with its
// records and a pose list (mapping/map_export.h). Input: trajectories.txt,
// "====" line, records_camera.txt, "====" line, a pose list.
#include "fuzz/fuzz_input.h"
#include "mapping/map_export.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  const auto files = fuzz::WriteParts(
      data, size, {"kapture/sensors/trajectories.txt", "kapture/sensors/records_camera.txt", "list/reference.txt"});
  fuzz::ExpectOnlyInputError([&] { ReadKaptureImagePoses(fuzz::WorkDir() / "kapture"); });
  fuzz::ExpectOnlyInputError([&] { ReadPoseList(files[2]); });
  return 0;
}
