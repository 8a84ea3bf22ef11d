#include "localization/descriptor_matching.h"

#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "localization/sift_features.h"

namespace proca {
namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

RowMatrix ToFloat(const std::uint8_t* d, std::size_t n) {
  RowMatrix m(static_cast<Eigen::Index>(n), kDescriptorSize);
  for (std::size_t i = 0; i < n * kDescriptorSize; ++i) m.data()[i] = d[i];
  return m;
}

}  // namespace

std::vector<DescriptorMatch> MatchDescriptors(const std::uint8_t* query, std::size_t nq, const std::uint8_t* reference,
                                              std::size_t nr, const MatchOptions& options) {
  std::vector<DescriptorMatch> matches;
  if (nq == 0 || nr == 0) return matches;
  const RowMatrix q = ToFloat(query, nq), r = ToFloat(reference, nr);
  const Eigen::VectorXf q2 = q.rowwise().squaredNorm(), r2 = r.rowwise().squaredNorm();
  // Squared distance = |a|^2 + |b|^2 - 2 a.b; the dot products in one GEMM.
  const RowMatrix dots = q * r.transpose();
  const auto n_q = static_cast<Eigen::Index>(nq), n_r = static_cast<Eigen::Index>(nr);
  std::vector<float> best_of_column(nr, std::numeric_limits<float>::max());
  std::vector<int> best_row_of_column(nr, -1);
  std::vector<int> best(nq, -1);
  std::vector<float> best_d(nq), second_d(nq);
  for (Eigen::Index i = 0; i < n_q; ++i) {
    float b1 = std::numeric_limits<float>::max(), b2 = b1;
    int j1 = -1;
    const float* row = dots.data() + i * n_r;
    for (Eigen::Index j = 0; j < n_r; ++j) {
      const float d = q2[i] + r2[j] - 2 * row[j];
      if (d < b1) {
        b2 = b1;
        b1 = d;
        j1 = static_cast<int>(j);
      } else if (d < b2) {
        b2 = d;
      }
      if (d < best_of_column[static_cast<std::size_t>(j)]) {
        best_of_column[static_cast<std::size_t>(j)] = d;
        best_row_of_column[static_cast<std::size_t>(j)] = static_cast<int>(i);
      }
    }
    best[static_cast<std::size_t>(i)] = j1;
    best_d[static_cast<std::size_t>(i)] = std::sqrt(std::max(0.f, b1));
    second_d[static_cast<std::size_t>(i)] = std::sqrt(std::max(0.f, b2));
  }
  for (std::size_t i = 0; i < nq; ++i) {
    const int j = best[i];
    if (j < 0 || best_d[i] > options.max_distance) continue;
    // A single reference descriptor has no second best: the ratio test passes.
    if (nr > 1 && options.ratio < 1 && !(best_d[i] < options.ratio * second_d[i])) continue;
    if (options.mutual && best_row_of_column[static_cast<std::size_t>(j)] != static_cast<int>(i)) continue;
    matches.push_back({static_cast<int>(i), j, best_d[i]});
  }
  return matches;
}

}  // namespace proca
