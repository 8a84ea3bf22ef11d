// The retrieval methods behind global_descriptor.h. Each method lives in its
// own file (tiny_descriptor.cc, densevlad_descriptor.cc,
// proca_descriptor.cc) and is one entry of the registry in
// global_descriptor.cc: what it checks of the options, how it learns from
// the reference images, how it reads back what its Save wrote. Nothing else
// dispatches on the method's name. Private to proca_retrieval.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "retrieval/global_descriptor.h"

namespace proca {

// Range checks of descriptor options: InputError prefixed by `origin` (the
// descriptor.json they were read from) when it is given.
class OptionChecker {
 public:
  explicit OptionChecker(std::string origin) : origin_(std::move(origin)) {}
  [[noreturn]] void Fail(const std::string& what) const;
  // "NAME V is out of range (LO to HI)" unless lo <= value <= hi.
  void Within(const char* name, long long value, long long lo, long long hi) const;

 private:
  std::string origin_;
};

struct DescriptorMethod {
  const char* name;  // --retrieval NAME, and "method" in descriptor.json
  // Fails through `checker` for an option of this method out of its range.
  void (*check)(const DescriptorOptions& options, const OptionChecker& checker);
  // Learns the method's parameters from the references; returns the
  // descriptor and the references' descriptors (row per image).
  std::unique_ptr<GlobalDescriptor> (*train)(const DescriptorOptions& options,
                                             const std::vector<std::filesystem::path>& references,
                                             std::vector<std::vector<float>>* reference_descriptors,
                                             const EncodeProgress& progress);
  // From a folder Save wrote; `description` is its descriptor.json.
  std::unique_ptr<GlobalDescriptor> (*load)(const std::filesystem::path& dir, const nlohmann::json& description);
};

extern const DescriptorMethod kTinyMethod;
extern const DescriptorMethod kDenseVladMethod;
extern const DescriptorMethod kProcaMethod;

// work(i) for i in [0, n) on `threads` threads, progress(done, n) after
// each; the first exception (an unreadable image, say) is rethrown after
// all stop.
void ParallelEncode(std::size_t n, int threads, const std::function<void(std::size_t)>& work,
                    const EncodeProgress& progress);

}  // namespace proca
