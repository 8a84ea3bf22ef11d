// A GPS list and its intrinsics (`proca map --gps`): mapping/map_input.h.
// Input: GPS list, "====" line, intrinsics.
#include "fuzz/fuzz_input.h"
#include "mapping/map_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::ClearWorkDir();
  const auto parts = fuzz::SplitParts(data, size, 2);
  const auto gps = fuzz::WriteFile("gps.txt", parts[0]);
  const auto intrinsics = fuzz::WriteFile("intrinsics.txt", parts[1]);
  // Two images the list may name (the reader checks they exist).
  fuzz::WriteFile("images/img_00001_c0_1.jpg", "x");
  fuzz::WriteFile("images/img_00002_c1_2.jpg", "x");
  fuzz::ExpectOnlyInputError([&] { MapInputFromGps(fuzz::WorkDir() / "images", gps, intrinsics); });
  return 0;
}
