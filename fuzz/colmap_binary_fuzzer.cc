// COLMAP binary models: mapping/colmap_model.h. Input: cameras.bin,
// "\n====\n", images.bin, "\n====\n", points3D.bin.
#include "fuzz/fuzz_input.h"
#include "mapping/colmap_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::ClearWorkDir();
  const auto parts = fuzz::SplitParts(data, size, 3);
  fuzz::WriteFile("model/cameras.bin", parts[0]);
  fuzz::WriteFile("model/images.bin", parts[1]);
  fuzz::WriteFile("model/points3D.bin", parts[2]);
  fuzz::ExpectOnlyInputError([&] { ReadColmapModel(fuzz::WorkDir() / "model", ColmapModelFormat::kBinary); });
  return 0;
}
