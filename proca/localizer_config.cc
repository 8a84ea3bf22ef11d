#include "proca/localizer_config.h"

#include "core/enum_names.h"
#include "core/input_error.h"

namespace proca {

namespace {

template <typename Enum, std::size_t N>
Enum Named(const std::string& name, const std::pair<Enum, const char*> (&names)[N], const char* what) {
  if (const std::optional<Enum> value = ValueNamed(names, name)) return *value;
  throw InputError("unknown " + std::string(what) + " '" + name + "' (known: " + KnownNamesIn(names) + ")");
}

constexpr std::pair<CandidateRetrieval, const char*> kRetrievalNames[] = {
    {CandidateRetrieval::kIndex, "index"},
    {CandidateRetrieval::kOracle, "oracle"},
    {CandidateRetrieval::kExhaustive, "exhaustive"},
    {CandidateRetrieval::kPairs, "pairs"},
};
constexpr std::pair<PoseMode, const char*> kModeNames[] = {
    {PoseMode::kRefine, "refine"},
    {PoseMode::kCopy, "copy"},
};

}  // namespace

std::string_view NameOf(CandidateRetrieval retrieval) { return NameIn(kRetrievalNames, retrieval); }

std::string_view NameOf(PoseMode mode) { return NameIn(kModeNames, mode); }

CandidateRetrieval CandidateRetrievalNamed(const std::string& name) {
  return Named(name, kRetrievalNames, "candidate retrieval");
}

PoseMode PoseModeNamed(const std::string& name) { return Named(name, kModeNames, "pose mode"); }

std::vector<std::string> CandidateRetrievalNames() { return NamesIn(kRetrievalNames); }

std::vector<std::string> PoseModeNames() { return NamesIn(kModeNames); }

void CheckLocalizerConfig(const LocalizerConfig& config) {
  if (config.top_k < 1) throw InputError("top_k must be at least 1, not " + std::to_string(config.top_k));
  if (config.rerank.k > 0 && config.retrieval != CandidateRetrieval::kIndex) {
    throw InputError("--rerank re-ranks a retrieval index's candidates; it needs --retrieval index");
  }
  if (config.mode == PoseMode::kCopy && config.retrieval == CandidateRetrieval::kExhaustive) {
    throw InputError("--mode copy needs ranked candidates (--retrieval index, oracle or pairs), not exhaustive");
  }
  if (config.mode == PoseMode::kCopy && config.rig) {
    throw InputError("--rig needs --mode refine: a copied pose has no correspondences to pool");
  }
}

}  // namespace proca
