#include "pipeline/query_candidates.h"

#include <algorithm>
#include <chrono>
#include <set>

#include <spdlog/spdlog.h>

#include "core/elapsed_time.h"
#include "core/input_error.h"
#include "localization/map_candidates.h"
#include "mapping/map_builder.h"

namespace proca {

namespace fs = std::filesystem;
using nlohmann::json;

CandidateSource::CandidateSource(const LocalizeOptions& options, const ReferenceMap& map)
    : options_(options), map_(map) {
  if (options.retrieval != "index") return;
  index_ = RetrievalIndex::Load(options.index);
  index_->CheckBuiltFor(map, "index " + options.index.string());
  for (std::uint32_t i = 0; i < map.images.size(); ++i) image_of_name_.emplace(map.images[i].name, i);
  if (options.rerank.k > 0) {
    if (!index_->descriptor().MeasuresViewShift()) {
      throw InputError("--rerank needs an index of PROCA place codes; " + options.index.string() + " holds " +
                       index_->method());
    }
    image_dir_ = MapImageDir(options.map);
    // The index numbers its references in its own order.
    index_row_.assign(map.images.size(), -1);
    for (std::size_t r = 0; r < index_->names().size(); ++r) {
      index_row_[image_of_name_.at(index_->names()[r])] = static_cast<std::ptrdiff_t>(r);
    }
    spdlog::info("localize: re-ranking the top {} within {} m by aligned place maps, {}", options.rerank.k,
                 options.rerank.radius_m,
                 index_->descriptor().KeepsRerankMaps()
                     ? "the references' read from the index"
                     : "each reference's computed from its image when first a candidate (proca index --rerank-maps "
                       "keeps them)");
  }
}

void CandidateSource::Rerank(const QueryItem& q, CandidateChoice* choice, json* seconds) const {
  if (options_.rerank.k <= 0 || !index_ || choice->images.size() < 2) return;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<ShiftCandidate> images;
  std::vector<Eigen::Vector3d> centres;
  for (std::size_t i = 0; i < choice->images.size() && i < static_cast<std::size_t>(options_.rerank.k); ++i) {
    const MapImage& im = map_.images[choice->images[i]];
    images.push_back({image_dir_ / im.name, index_row_[choice->images[i]]});
    centres.push_back(im.pose.Center());
  }
  std::vector<std::optional<ViewShift>> measured;
  const std::vector<std::size_t> order =
      ShiftAlignedOrder(index_->descriptor(), q.image, images, centres, options_.rerank, &measured);
  const CandidateChoice before = *choice;
  for (std::size_t i = 0; i < order.size(); ++i) {
    choice->images[i] = before.images[order[i]];
    if (order[i] < before.scores.size()) choice->scores[i] = before.scores[order[i]];
  }
  choice->rerank = json::array();
  if (std::any_of(measured.begin(), measured.end(), [](const auto& m) { return m.has_value(); })) {
    for (std::size_t i = 0; i < choice->images.size(); ++i) {
      const std::optional<ViewShift> m = i < order.size() ? measured[order[i]] : std::nullopt;  // beyond K: none
      choice->rerank.push_back(m ? json{{"correlation", m->correlation}, {"shift", m->shift}} : json(nullptr));
    }
  }
  (*seconds)["retrieval"] = seconds->value("retrieval", 0.0) + SecondsSince(t0);
}

std::vector<std::uint32_t> CandidateSource::For(const QueryItem& q, bool all, std::vector<float>* scores, json* line,
                                                json* seconds) {
  std::vector<std::uint32_t> candidates;
  const int k = all ? static_cast<int>(map_.images.size()) : options_.top_k;
  if (options_.retrieval == "index") {
    const auto tr = std::chrono::steady_clock::now();
    try {
      const std::vector<float> d = index_->descriptor().Encode(q.image);
      for (const RetrievalHit& h : index_->Search(d, k, options_.same_camera ? q.camera_key : "")) {
        candidates.push_back(image_of_name_.at(h.name));
        scores->push_back(h.score);
      }
    } catch (const InputError& e) {
      (*line)["message"] = e.what();  // the query fails later, with no candidates
    }
    (*seconds)["retrieval"] = SecondsSince(tr);
  } else if (options_.retrieval == "oracle") {
    OracleOptions oracle;
    oracle.k = k;
    oracle.max_view_angle_deg = options_.oracle_max_angle_deg;
    if (options_.same_camera) {
      for (std::uint32_t c = 0; c < map_.cameras.size(); ++c) {
        if (map_.cameras[c].key == q.camera_key) oracle.camera = c;
      }
    }
    candidates = OracleCandidates(map_, *q.truth, oracle);
  } else {
    for (std::uint32_t i = 0; i < map_.images.size(); ++i) candidates.push_back(i);
  }
  return candidates;
}

CandidateChoice ChooseCandidates(const std::vector<std::uint32_t>& ranked, const std::vector<float>& scores,
                                 const PositionPrior* prior, const MapSpatialIndex* spatial,
                                 const LocalizeOptions& options) {
  CandidateChoice c;
  if (prior == nullptr) {
    // An exhaustive list is every reference image, not its first k.
    const std::size_t k = options.retrieval == "exhaustive" ? ranked.size() : static_cast<std::size_t>(options.top_k);
    for (std::size_t i = 0; i < ranked.size() && c.images.size() < k; ++i) {
      c.images.push_back(ranked[i]);
      if (i < scores.size()) c.scores.push_back(scores[i]);
    }
    return c;
  }
  const std::vector<std::size_t> near = spatial->ImagesWithin(prior->centre, prior->radius_m);
  if (options.retrieval == "exhaustive") {
    for (std::size_t n : near) c.images.push_back(static_cast<std::uint32_t>(n));
    return c;
  }
  const std::set<std::size_t> inside(near.begin(), near.end());
  for (std::size_t i = 0; i < ranked.size() && c.images.size() < static_cast<std::size_t>(options.top_k); ++i) {
    if (!inside.count(ranked[i])) continue;
    c.images.push_back(ranked[i]);
    if (i < scores.size()) c.scores.push_back(scores[i]);
  }
  return c;
}

}  // namespace proca
