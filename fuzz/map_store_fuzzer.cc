// The map store (map.proca): mapping/map_store.h. The header is magic (8
// bytes), version (4), payload size (8) and the payload's FNV-1a hash (8).
#include <cstring>

#include "fuzz/fuzz_input.h"
#include "mapping/map_store.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::ClearWorkDir();
  std::string_view input(reinterpret_cast<const char*>(data), size);
  const bool fix = fuzz::FixChecksum(&input);
  std::string bytes(input);
  constexpr std::size_t kHeader = 8 + 4 + 8 + 8;
  if (fix && bytes.size() >= kHeader) {
    const std::uint64_t payload = bytes.size() - kHeader;
    const std::uint64_t sum = Fnv1a64(bytes.data() + kHeader, payload);
    std::memcpy(bytes.data() + 12, &payload, 8);
    std::memcpy(bytes.data() + 20, &sum, 8);
  }
  const auto path = fuzz::WriteFile("map.proca", bytes);
  fuzz::ExpectOnlyInputError([&] { LoadReferenceMap(path); });
  return 0;
}
