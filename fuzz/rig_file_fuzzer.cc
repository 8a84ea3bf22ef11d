// Query rig files (`localize --rig FILE`): localization/query_rig.h.
#include "fuzz/fuzz_input.h"
#include "localization/query_rig.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::ClearWorkDir();
  const auto path = fuzz::WriteFile("rig.txt", {reinterpret_cast<const char*>(data), size});
  fuzz::ExpectOnlyInputError([&] { ReadRigFile(path); });
  return 0;
}
