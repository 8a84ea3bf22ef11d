// Where a query's candidate reference images come from in `proca
// localize`: the retrieval index's ranking, the oracle's (from the ground
// truth) or every image of the map; and, with a sequence prior, the
// ranked images inside the prior's circle.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "localization/sequence_prior.h"
#include "mapping/map_store.h"
#include "mapping/point_cloud.h"
#include "pipeline/localize_options.h"
#include "pipeline/query_set.h"
#include "retrieval/retrieval_index.h"

namespace proca {

// The candidates chosen for a query, with their retrieval scores and,
// once re-ranked, what the re-ranking measured of each ({correlation,
// shift} in image widths; null for one it did not align; empty when it
// aligned none: fewer than two within the radius).
struct CandidateChoice {
  std::vector<std::uint32_t> images;
  nlohmann::json scores = nlohmann::json::array();
  nlohmann::json rerank = nlohmann::json::array();
};

class CandidateSource {
 public:
  // Loads and checks the index for --retrieval index.
  CandidateSource(const LocalizeOptions& options, const ReferenceMap& map);

  // Ranked candidates (map image indices), the top k or, with `all`, every
  // image the retrieval ranks (a position prior then picks among them);
  // the index's scores go into `scores`, its time into `seconds`. A query
  // the index cannot encode gets none, and its message in `line`.
  std::vector<std::uint32_t> For(const QueryItem& q, bool all, std::vector<float>* scores, nlohmann::json* line,
                                 nlohmann::json* seconds);

  // With --rerank, re-orders a choice of candidates by the aligned place
  // maps (ShiftAlignedOrder; the references' images from the map's image
  // folder), its time added to the retrieval's.
  void Rerank(const QueryItem& q, CandidateChoice* choice, nlohmann::json* seconds) const;

 private:
  const LocalizeOptions& options_;
  const ReferenceMap& map_;
  std::optional<RetrievalIndex> index_;
  std::map<std::string, std::uint32_t> image_of_name_;
  std::filesystem::path image_dir_;   // --rerank: the map's reference images
  std::vector<std::ptrdiff_t> index_row_;  // --rerank: each map image's row in the index
};

// A query's candidates: the first top-k of the ranking, or with a prior
// the first top-k of those whose camera centre lies in the prior's circle
// (for an unranked exhaustive list: all, or all in the circle nearest first).
CandidateChoice ChooseCandidates(const std::vector<std::uint32_t>& ranked, const std::vector<float>& scores,
                                 const PositionPrior* prior, const MapSpatialIndex* spatial,
                                 const LocalizeOptions& options);

}  // namespace proca
