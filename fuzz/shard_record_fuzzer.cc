// A part's record, as `proca merge` reads it (OUT.shard.json):
// pipeline/query_shard.h.
#include "fuzz/fuzz_input.h"
#include "pipeline/query_shard.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::ClearWorkDir();
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const auto record = fuzz::WriteFile("part.txt.shard.json", bytes);
  fuzz::ExpectOnlyInputError([&] { ReadShardRecord(record.parent_path() / "part.txt"); });
  return 0;
}
