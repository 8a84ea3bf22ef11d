// A retrieval index folder: its manifest, its descriptor's description and
// the descriptors (retrieval/retrieval_index.h). Input: one mode byte (odd:
// the descriptors' checksum is recomputed), manifest.json, "====" line,
// descriptor/descriptor.json, "====" line, descriptors.f32.
#include "fuzz/fuzz_input.h"
#include "retrieval/retrieval_index.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::ClearWorkDir();
  std::string_view input(reinterpret_cast<const char*>(data), size);
  const bool fix = fuzz::FixChecksum(&input);
  const auto parts = fuzz::SplitParts(reinterpret_cast<const std::uint8_t*>(input.data()), input.size(), 3);
  fuzz::WriteFile("index/manifest.json", parts[0]);
  fuzz::WriteFile("index/descriptor/descriptor.json", parts[1]);
  fuzz::WriteFile("index/descriptors.f32", fix ? fuzz::WithTrailingChecksum(parts[2]) : std::string(parts[2]));
  fuzz::ExpectOnlyInputError([&] { RetrievalIndex::Load(fuzz::WorkDir() / "index"); });
  return 0;
}
