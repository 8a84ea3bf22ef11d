// Sideways view offsets between two place maps (global_descriptor.h,
// ViewShift): a map is pooled into horizontal bands and seen as a row of
// columns, each column a unit vector (every channel of every band); the
// shift is where the mean cosine of the overlapping columns peaks.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "retrieval/global_descriptor.h"

namespace proca {

// A channel-major C x S x S map as S unit columns of C * bands floats,
// column-major (column x at [x * C * bands]); rows are averaged over `bands`
// equal bands. A zero column stays zero.
// Rows [first_row, last_row) only (last_row -1: to the bottom).
std::vector<float> BandColumns(const std::vector<float>& map, int channels, int size, int bands, int first_row = 0,
                               int last_row = -1);

// The shift (in columns, refined to a fraction by a parabola through the
// peak and its neighbours, divided by the column count) in [-max_shift,
// max_shift] columns that maximises the mean cosine of query column x and
// candidate column x + shift over their overlap.
ViewShift MatchViewShift(const std::vector<float>& query, const std::vector<float>& candidate, int columns,
                         int max_shift);

// Re-ranking of a search's best candidates by the aligned place maps:
// among the first `k` candidates whose camera centre lies within
// `radius_m` of the first's (frames of the first one's place; 2 m = where
// the training's negatives begin), the one whose map, aligned sideways to
// the query's (ViewShift), correlates best comes first. Aligned, a small
// turn of the camera no longer decides which of a street's frames a metre
// apart matches best, as it does for the pooled global code; the radius
// keeps another place from being promoted.
struct ShiftRerankOptions {
  int k = 0;  // 0: off
  double radius_m = 2;
};

// The positions of `candidates` (best first; their images and camera
// centres) in the new order: the re-ranked ones sorted by correlation in
// the places they held, the rest where they were. Identity when off or for
// a method that does not measure shifts. `measured`, when given, gets
// each candidate's measured shift in the candidates' order (nullopt for
// those not re-ranked).
std::vector<std::size_t> ShiftAlignedOrder(const GlobalDescriptor& descriptor, const std::filesystem::path& query,
                                           const std::vector<ShiftCandidate>& candidates,
                                           const std::vector<Eigen::Vector3d>& centres,
                                           const ShiftRerankOptions& options,
                                           std::vector<std::optional<ViewShift>>* measured = nullptr);
// The same for a query whose re-ranking map the descriptor's
// Encode(image, &query_columns) gave.
std::vector<std::size_t> ShiftAlignedOrder(const GlobalDescriptor& descriptor, const std::vector<float>& query_columns,
                                           const std::vector<ShiftCandidate>& candidates,
                                           const std::vector<Eigen::Vector3d>& centres,
                                           const ShiftRerankOptions& options,
                                           std::vector<std::optional<ViewShift>>* measured = nullptr);

}  // namespace proca
