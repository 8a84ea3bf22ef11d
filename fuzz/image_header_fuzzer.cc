// Image sizes from JPEG / PNG headers, read without decoding:
// dataset/image_header.h.
#include "dataset/image_header.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::ClearWorkDir();
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  fuzz::ExpectOnlyInputError([&] { ReadImageSize(fuzz::WriteFile("a.jpg", bytes)); });
  fuzz::ExpectOnlyInputError([&] { ReadImageSize(fuzz::WriteFile("b.png", bytes)); });
  return 0;
}
