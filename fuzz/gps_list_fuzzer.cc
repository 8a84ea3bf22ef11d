// A GPS list and its intrinsics (`proca map --gps`): mapping/map_input.h.
// Input: GPS list, "====" line, intrinsics.
#include "fuzz/fuzz_input.h"
#include "mapping/map_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  const auto files = fuzz::WriteParts(data, size, {"gps.txt", "intrinsics.txt"});
  // Two images the list may name (the reader checks they exist).
  fuzz::WriteFile("images/img_00001_c0_1.jpg", "x");
  fuzz::WriteFile("images/img_00002_c1_2.jpg", "x");
  fuzz::ExpectOnlyInputError([&] { MapInputFromGps(fuzz::WorkDir() / "images", files[0], files[1]); });
  return 0;
}
