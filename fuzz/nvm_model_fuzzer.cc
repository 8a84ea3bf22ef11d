// VisualSfM NVM models, the original CMU-Seasons' 3D-models:
// dataset/nvm_model_io.h.
#include "dataset/nvm_model_io.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::ClearWorkDir();
  const auto path = fuzz::WriteFile("model.nvm", {reinterpret_cast<const char*>(data), size});
  fuzz::ExpectOnlyInputError([&] { ReadNvmModel(path); });
  return 0;
}
