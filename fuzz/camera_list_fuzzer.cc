// intrinsics.txt and query lists (`name MODEL W H params`):
// dataset/camera_list_io.h.
#include "dataset/camera_list_io.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::ClearWorkDir();
  const auto path = fuzz::WriteFile("cameras.txt", {reinterpret_cast<const char*>(data), size});
  fuzz::ExpectOnlyInputError([&] { ReadIntrinsics(path); });
  fuzz::ExpectOnlyInputError([&] { ReadQueryList(path); });
  return 0;
}
