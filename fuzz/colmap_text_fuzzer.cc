// COLMAP text models: mapping/colmap_model.h. Input: cameras.txt,
// "====" line, images.txt, "====" line, points3D.txt.
#include "fuzz/fuzz_input.h"
#include "mapping/colmap_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::WriteParts(data, size, {"model/cameras.txt", "model/images.txt", "model/points3D.txt"});
  fuzz::ExpectOnlyInputError([&] { ReadColmapModel(fuzz::WorkDir() / "model", ColmapModelFormat::kText); });
  return 0;
}
