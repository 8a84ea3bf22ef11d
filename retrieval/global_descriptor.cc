#include "retrieval/global_descriptor.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <mutex>

#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "core/parallel_for.h"
#include "retrieval/descriptor_methods.h"

namespace proca {
namespace {

// The registry: every retrieval method, in the order help texts list them.
const DescriptorMethod* const kMethods[] = {&kTinyMethod, &kDenseVladMethod, &kProcaMethod};

const DescriptorMethod* FindMethod(const std::string& name) {
  for (const DescriptorMethod* m : kMethods) {
    if (name == m->name) return m;
  }
  return nullptr;
}

}  // namespace

void OptionChecker::Fail(const std::string& what) const {
  throw InputError(origin_.empty() ? what : origin_ + ": " + what);
}

void OptionChecker::Within(const char* name, long long value, long long lo, long long hi) const {
  if (value < lo || value > hi) {
    Fail(std::string(name) + " " + std::to_string(value) + " is out of range (" + std::to_string(lo) + " to " +
         std::to_string(hi) + ")");
  }
}

void ParallelEncode(std::size_t n, int threads, const std::function<void(std::size_t)>& work,
                    const EncodeProgress& progress) {
  std::atomic<std::size_t> done{0};
  std::mutex mutex;
  ParallelFor(n, threads, [&](std::size_t i) {
    work(i);
    const std::size_t d = ++done;
    if (progress) {
      std::lock_guard<std::mutex> lock(mutex);
      progress(std::min(d, n), n);
    }
  });
}

std::vector<std::string> RetrievalMethodNames() {
  std::vector<std::string> names;
  for (const DescriptorMethod* m : kMethods) names.emplace_back(m->name);
  return names;
}

std::string KnownRetrievalMethods() {
  std::string list;
  for (const DescriptorMethod* m : kMethods) list += (list.empty() ? "" : ", ") + std::string(m->name);
  return list;
}

void CheckDescriptorOptions(const DescriptorOptions& options, const std::string& origin) {
  const OptionChecker checker(origin);
  checker.Within("--encode-threads", options.threads, 1, 1024);
  if (const DescriptorMethod* method = FindMethod(options.method)) method->check(options, checker);
  if (!std::isfinite(options.whitening_shrinkage) || options.whitening_shrinkage < 0) {
    checker.Fail("--whitening-shrinkage must be finite and >= 0");
  }
}

std::vector<ViewShift> GlobalDescriptor::ViewShifts(const std::filesystem::path&,
                                                   const std::vector<ShiftCandidate>&) const {
  return {};
}

std::vector<ViewShift> GlobalDescriptor::ViewShifts(const std::vector<float>&,
                                                   const std::vector<ShiftCandidate>&) const {
  return {};
}

std::unique_ptr<GlobalDescriptor> TrainGlobalDescriptor(const DescriptorOptions& options,
                                                        const std::vector<std::filesystem::path>& refs,
                                                        std::vector<std::vector<float>>* out,
                                                        const EncodeProgress& progress) {
  if (refs.empty()) throw InputError("no reference images to encode");
  CheckDescriptorOptions(options, "");
  const DescriptorMethod* method = FindMethod(options.method);
  if (!method) {
    throw InputError("unknown retrieval method '" + options.method + "' (known: " + KnownRetrievalMethods() + ")");
  }
  return method->train(options, refs, out, progress);
}

std::unique_ptr<GlobalDescriptor> LoadGlobalDescriptor(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / "descriptor.json";
  std::ifstream in(file);
  if (!in) throw InputError::InFile(file.string(), "cannot open");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("method")) throw InputError::InFile(file.string(), "not a descriptor description");
  std::string name;
  try {
    name = j.at("method").get<std::string>();
    if (const DescriptorMethod* method = FindMethod(name)) return method->load(dir, j);
  } catch (const nlohmann::json::exception& e) {
    throw InputError::InFile(file.string(), std::string("bad field: ") + e.what());
  }
  throw InputError::InFile(file.string(), "unknown retrieval method '" + name + "'");
}

}  // namespace proca
