// The localize log (JSON lines) as the copy protocol and a resumed run
// read it: pipeline/localize_log.h.
#include "fuzz/fuzz_input.h"
#include "pipeline/localize_log.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace proca;
  fuzz::ClearWorkDir();
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const auto log = fuzz::WriteFile("run.log.jsonl", bytes);
  fuzz::ExpectOnlyInputError([&] { ReadLoggedRetrievals(log); });
  fuzz::ExpectOnlyInputError([&] {
    for (const auto& [name, line] : ResumeLog(log)) PoseFromJson(line);
  });
  return 0;
}
