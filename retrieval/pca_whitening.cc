#include "retrieval/pca_whitening.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "core/input_error.h"

namespace proca {

PcaWhitening PcaWhitening::Learn(const std::vector<std::vector<float>>& rows, int dimension, double shrinkage,
                                 bool centre, bool whiten) {
  const auto n = static_cast<Eigen::Index>(rows.size());
  if (n < 2) throw InputError("PCA-whitening needs at least 2 reference images");
  const auto D = static_cast<Eigen::Index>(rows.front().size());
  Eigen::MatrixXd X(n, D);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < D; ++j) X(i, j) = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
  }
  const Eigen::RowVectorXd mu = centre ? Eigen::RowVectorXd(X.colwise().mean()) : Eigen::RowVectorXd::Zero(D);
  X.rowwise() -= mu;
  const Eigen::MatrixXd gram = X * X.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(gram);
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // ascending
  const Eigen::Index d = std::min<Eigen::Index>(dimension, centre ? n - 1 : n);
  double mean_var = 0;
  int kept = 0;
  for (Eigen::Index k = 0; k < d; ++k) {
    const double l = lambda(n - 1 - k);
    if (l > 1e-12 * std::max(1.0, lambda(n - 1))) {
      mean_var += l;
      ++kept;
    }
  }
  if (kept == 0) throw InputError("PCA-whitening: the reference descriptors are all equal");
  mean_var /= kept;
  PcaWhitening p;
  p.mean.assign(mu.data(), mu.data() + D);
  p.projection.rows = static_cast<std::size_t>(kept);
  p.projection.cols = static_cast<std::size_t>(D);
  p.projection.data.resize(p.projection.rows * p.projection.cols);
  for (int k = 0; k < kept; ++k) {
    const double l = lambda(n - 1 - k);
    // Unit principal direction X^T u / sqrt(lambda), then the whitening scale.
    const Eigen::VectorXd v = X.transpose() * eig.eigenvectors().col(n - 1 - k) / std::sqrt(l);
    const double scale = whiten ? 1.0 / std::sqrt(l + shrinkage * mean_var) * std::sqrt(mean_var) : 1.0;
    for (Eigen::Index j = 0; j < D; ++j) p.projection.data[static_cast<std::size_t>(k * D + j)] = static_cast<float>(v(j) * scale);
  }
  return p;
}

std::vector<float> PcaWhitening::Apply(const std::vector<float>& x) const {
  const std::size_t D = projection.cols;
  std::vector<double> centred(D);
  for (std::size_t j = 0; j < D; ++j) centred[j] = static_cast<double>(x[j]) - mean[j];
  std::vector<float> y(projection.rows);
  double norm = 0;
  for (std::size_t k = 0; k < projection.rows; ++k) {
    const float* row = projection.data.data() + k * D;
    double s = 0;
    for (std::size_t j = 0; j < D; ++j) s += row[j] * centred[j];
    y[k] = static_cast<float>(s);
    norm += s * s;
  }
  norm = std::sqrt(norm);
  if (norm > 0) {
    for (float& v : y) v = static_cast<float>(v / norm);
  }
  return y;
}

}  // namespace proca
