// COLMAP text models: mapping/colmap_model.h. Input: cameras.txt,
// "====" line, images.txt, "====" line, points3D.txt.
#include "fuzz/fuzz_input.h"
#include "mapping/colmap_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::ClearWorkDir();
  const auto parts = fuzz::SplitParts(data, size, 3);
  fuzz::WriteFile("model/cameras.txt", parts[0]);
  fuzz::WriteFile("model/images.txt", parts[1]);
  fuzz::WriteFile("model/points3D.txt", parts[2]);
  fuzz::ExpectOnlyInputError([&] { ReadColmapModel(fuzz::WorkDir() / "model", ColmapModelFormat::kText); });
  return 0;
}
