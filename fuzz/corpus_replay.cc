// Runs every fuzz target once over each file of its committed corpus
// (CORPUS/NAME/*): the seeds and the inputs of crashes found and fixed. A
// regression fails here in any build, without Clang or libFuzzer.
//   fuzz_corpus_replay CORPUS
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#define FUZZ_TARGET(name) extern "C" int Fuzz_##name(const std::uint8_t* data, std::size_t size);
#include "fuzz_targets.inc"
#undef FUZZ_TARGET

namespace {

struct Target {
  const char* name;
  int (*run)(const std::uint8_t*, std::size_t);
};

#define FUZZ_TARGET(name) {#name, Fuzz_##name},
const Target kTargets[] = {
#include "fuzz_targets.inc"
};
#undef FUZZ_TARGET

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_corpus_replay CORPUS_DIR\n");
    return 2;
  }
  int inputs = 0, targets_without_inputs = 0;
  for (const Target& t : kTargets) {
    const fs::path dir = fs::path(argv[1]) / t.name;
    std::vector<fs::path> files;
    if (fs::is_directory(dir)) {
      for (const auto& e : fs::directory_iterator(dir)) {
        if (e.is_regular_file()) files.push_back(e.path());
      }
    }
    if (files.empty()) ++targets_without_inputs;
    for (const fs::path& f : files) {
      std::ifstream in(f, std::ios::binary);
      const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      try {
        t.run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s: escaped the parser: %s\n", t.name, f.string().c_str(), e.what());
        return 1;
      }
      ++inputs;
    }
  }
  std::printf("fuzz corpus: %d inputs over %zu targets replayed\n", inputs, std::size(kTargets));
  if (targets_without_inputs > 0) {
    std::fprintf(stderr, "%d targets have no corpus\n", targets_without_inputs);
    return 1;
  }
  return 0;
}
