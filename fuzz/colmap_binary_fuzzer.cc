// COLMAP binary models: mapping/colmap_model.h. Input: cameras.bin,
// "\n====\n", images.bin, "\n====\n", points3D.bin.
#include "fuzz/fuzz_input.h"
#include "mapping/colmap_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::WriteParts(data, size, {"model/cameras.bin", "model/images.bin", "model/points3D.bin"});
  fuzz::ExpectOnlyInputError([&] { ReadColmapModel(fuzz::WorkDir() / "model", ColmapModelFormat::kBinary); });
  return 0;
}
