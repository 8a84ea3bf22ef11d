#include "retrieval/view_shift.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <functional>
#include <numeric>

#include <Eigen/Core>

namespace proca {

std::vector<float> BandColumns(const std::vector<float>& map, int channels, int size, int bands, int first_row,
                               int last_row) {
  if (last_row < 0) last_row = size;
  const int rows = last_row - first_row;
  const std::size_t depth = static_cast<std::size_t>(channels) * bands;
  std::vector<float> columns(depth * size, 0.f);
  for (int c = 0; c < channels; ++c) {
    for (int b = 0; b < bands; ++b) {
      const int y0 = first_row + b * rows / bands, y1 = first_row + (b + 1) * rows / bands;
      for (int x = 0; x < size; ++x) {
        double s = 0;
        for (int y = y0; y < y1; ++y) s += map[(static_cast<std::size_t>(c) * size + y) * size + x];
        columns[x * depth + static_cast<std::size_t>(c) * bands + b] = static_cast<float>(s / std::max(1, y1 - y0));
      }
    }
  }
  for (int x = 0; x < size; ++x) {
    float* col = columns.data() + x * depth;
    double n = 0;
    for (std::size_t k = 0; k < depth; ++k) n += static_cast<double>(col[k]) * col[k];
    const float inv = n > 0 ? static_cast<float>(1 / std::sqrt(n)) : 0.f;
    for (std::size_t k = 0; k < depth; ++k) col[k] *= inv;
  }
  return columns;
}

ViewShift MatchViewShift(const std::vector<float>& query, const std::vector<float>& candidate, int columns,
                         int max_shift) {
  const Eigen::Index depth = static_cast<Eigen::Index>(query.size() / columns);
  max_shift = std::min(max_shift, columns - 1);
  // Every pair of columns' cosine in one matrix product; a shift's score is
  // the mean of one diagonal.
  using ColumnMatrix = Eigen::Map<const Eigen::MatrixXf>;
  const Eigen::MatrixXf cosine = ColumnMatrix(query.data(), depth, columns).transpose() *
                                 ColumnMatrix(candidate.data(), depth, columns);
  std::vector<double> score(2 * max_shift + 1, -std::numeric_limits<double>::infinity());
  for (int s = -max_shift; s <= max_shift; ++s) {
    double sum = 0;
    int overlap = 0;
    for (int x = std::max(0, -s); x < columns && x + s < columns; ++x) {
      sum += cosine(x, x + s);
      ++overlap;
    }
    if (overlap > 0) score[s + max_shift] = sum / overlap;
  }
  int best = 0;
  for (int i = 1; i < static_cast<int>(score.size()); ++i) {
    if (score[i] > score[best]) best = i;
  }
  double offset = 0;
  if (best > 0 && best + 1 < static_cast<int>(score.size())) {
    const double l = score[best - 1], m = score[best], r = score[best + 1];
    const double curvature = l - 2 * m + r;
    if (curvature < 0) offset = 0.5 * (l - r) / curvature;
  }
  ViewShift v;
  v.shift = (best - max_shift + offset) / columns;
  v.correlation = score[best];
  return v;
}

namespace {

// `shifts_of` measures the chosen candidates against the query.
std::vector<std::size_t> AlignedOrder(
    const GlobalDescriptor& descriptor,
    const std::function<std::vector<ViewShift>(const std::vector<ShiftCandidate>&)>& shifts_of,
    const std::vector<ShiftCandidate>& candidates, const std::vector<Eigen::Vector3d>& centres,
    const ShiftRerankOptions& options, std::vector<std::optional<ViewShift>>* measured) {
  if (measured) measured->assign(candidates.size(), std::nullopt);
  std::vector<std::size_t> order(candidates.size());
  std::iota(order.begin(), order.end(), 0);
  if (options.k < 2 || candidates.size() < 2 || !descriptor.MeasuresViewShift()) return order;
  std::vector<std::size_t> places;  // positions re-ranked
  std::vector<ShiftCandidate> images;
  for (std::size_t i = 0; i < candidates.size() && i < static_cast<std::size_t>(options.k); ++i) {
    if ((centres[i] - centres[0]).norm() > options.radius_m) continue;
    places.push_back(i);
    images.push_back(candidates[i]);
  }
  if (places.size() < 2) return order;
  const std::vector<ViewShift> shifts = shifts_of(images);
  if (measured) {
    for (std::size_t j = 0; j < places.size(); ++j) (*measured)[places[j]] = shifts[j];
  }
  std::vector<std::size_t> by(places.size());
  std::iota(by.begin(), by.end(), 0);
  std::stable_sort(by.begin(), by.end(),
                   [&](std::size_t a, std::size_t b) { return shifts[a].correlation > shifts[b].correlation; });
  for (std::size_t j = 0; j < places.size(); ++j) order[places[j]] = places[by[j]];
  return order;
}

}  // namespace

std::vector<std::size_t> ShiftAlignedOrder(const GlobalDescriptor& descriptor, const std::filesystem::path& query,
                                           const std::vector<ShiftCandidate>& candidates,
                                           const std::vector<Eigen::Vector3d>& centres,
                                           const ShiftRerankOptions& options,
                                           std::vector<std::optional<ViewShift>>* measured) {
  return AlignedOrder(
      descriptor, [&](const std::vector<ShiftCandidate>& c) { return descriptor.ViewShifts(query, c); }, candidates,
      centres, options, measured);
}

std::vector<std::size_t> ShiftAlignedOrder(const GlobalDescriptor& descriptor, const std::vector<float>& query_columns,
                                           const std::vector<ShiftCandidate>& candidates,
                                           const std::vector<Eigen::Vector3d>& centres,
                                           const ShiftRerankOptions& options,
                                           std::vector<std::optional<ViewShift>>* measured) {
  return AlignedOrder(
      descriptor, [&](const std::vector<ShiftCandidate>& c) { return descriptor.ViewShifts(query_columns, c); },
      candidates, centres, options, measured);
}

}  // namespace proca
