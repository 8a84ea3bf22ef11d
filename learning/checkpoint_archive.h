// Reading the metadata of a PROCA checkpoint (a torch archive). Private to
// learning/: includes torch.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include <torch/torch.h>

#include "core/input_error.h"
#include "core/text_io.h"
#include "learning/proca_config.h"
#include "learning/zip_crc.h"

namespace proca {

inline torch::Tensor TextTensor(const std::string& text) {
  return torch::from_blob(const_cast<char*>(text.data()), {static_cast<int64_t>(text.size())}, torch::kUInt8)
      .clone();
}

inline std::string TensorText(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous().to(torch::kUInt8);
  return std::string(reinterpret_cast<const char*>(c.data_ptr<std::uint8_t>()), c.numel());
}

// A checkpoint's checksum (FileFingerprint, decimal) is written beside it:
// torch's zip reader does not check member CRCs, so a flipped byte in the
// weights would load silently. Checkpoints from before have none.
inline std::filesystem::path ChecksumFile(const std::filesystem::path& checkpoint) {
  return checkpoint.string() + ".fnv1a";
}

// Throws InputError (`what` names the network) if a weight or buffer of
// `module` is NaN or infinite.
inline void CheckFiniteWeights(const torch::nn::Module& module, const std::string& what) {
  for (const torch::Tensor& t : module.parameters()) {
    if (!torch::isfinite(t).all().item<bool>()) throw InputError(what + " holds weights that are not finite");
  }
  for (const torch::Tensor& t : module.buffers()) {
    if (t.is_floating_point() && !torch::isfinite(t).all().item<bool>()) {
      throw InputError(what + " holds buffers that are not finite");
    }
  }
}

struct CheckpointHeader {
  ProcaModelSpec spec;
  int iteration = 0;
};

// Opens a checkpoint and reads its spec and iteration. Throws InputError
// naming the file if it is missing, truncated or not a PROCA checkpoint.
inline CheckpointHeader OpenCheckpoint(const std::filesystem::path& path, torch::serialize::InputArchive* archive) {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path.string() + ": checkpoint not found");
  std::ifstream sum(ChecksumFile(path));
  std::string expected;
  if (sum >> expected) {
    if (expected != std::to_string(FileFingerprint(path))) {
      throw InputError(path.string() + ": checkpoint is corrupted (its bytes do not match " +
                       ChecksumFile(path).filename().string() + ")");
    }
  } else if (const std::string problem = ZipCrcProblem(path); !problem.empty()) {
    // Without its checksum file the archive's own CRCs are what is left.
    throw InputError(path.string() + ": checkpoint is corrupted (" + problem + ")");
  }
  CheckpointHeader h;
  try {
    archive->load_from(path.string());
    torch::Tensor spec, iteration;
    archive->read("meta/spec", spec);
    archive->read("meta/iteration", iteration);
    h.iteration = static_cast<int>(iteration.item<int64_t>());
    h.spec = ProcaModelSpecFromJson(TensorText(spec), path.string());
  } catch (const c10::Error& e) {
    const std::string what = e.what_without_backtrace();
    throw InputError(path.string() + ": not a readable PROCA checkpoint (" + what.substr(0, what.find('\n')) + ")");
  }
  return h;
}

}  // namespace proca
