// VisualSfM NVM models, the original CMU-Seasons' 3D-models:
// dataset/nvm_model_io.h.
#include "dataset/nvm_model_io.h"
#include "fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto files = proca::fuzz::WriteParts(data, size, {"model.nvm"});  // one part: the whole input
  proca::fuzz::ExpectOnlyInputError([&] { proca::ReadNvmModel(files[0]); });
  return 0;
}
