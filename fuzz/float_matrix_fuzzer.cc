// Float matrices (descriptors.f32, PCA parameters): retrieval/float_matrix_io.h.
#include "fuzz/fuzz_input.h"
#include "retrieval/float_matrix_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::ClearWorkDir();
  std::string_view input(reinterpret_cast<const char*>(data), size);
  const bool fix = fuzz::FixChecksum(&input);
  const auto path = fuzz::WriteFile("m.f32", fix ? fuzz::WithTrailingChecksum(input) : std::string(input));
  fuzz::ExpectOnlyInputError([&] { ReadFloatMatrix(path); });
  return 0;
}
