// PCA-whitening learned from a few hundred high-dimensional descriptors
// (n << D: the eigenvectors come from the n x n Gram matrix). Private to
// proca_retrieval.
#pragma once

#include <vector>

#include "retrieval/float_matrix_io.h"

namespace proca {

struct PcaWhitening {
  std::vector<float> mean;  // D
  FloatMatrix projection;   // d x D, rows scaled by the whitening

  // `rows`: n descriptors of size D. d = min(dimension, n - 1). Shrinkage s
  // whitens by 1 / sqrt(lambda + s * mean(lambda)).
  static PcaWhitening Learn(const std::vector<std::vector<float>>& rows, int dimension, double shrinkage);
  // Projects, whitens and L2-normalises.
  std::vector<float> Apply(const std::vector<float>& x) const;
  int OutputDimension() const { return static_cast<int>(projection.rows); }
};

}  // namespace proca
