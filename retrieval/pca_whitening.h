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
  //   centre = false: directions of the uncentred rows (mean stored as 0),
  //     d = min(dimension, n); with d = n the projection keeps every inner
  //     product with a reference, so the ranking of the input is kept
  //     exactly in n floats.
  //   whiten = false: a plain projection (no rescaling of the directions).
  static PcaWhitening Learn(const std::vector<std::vector<float>>& rows, int dimension, double shrinkage,
                            bool centre = true, bool whiten = true);
  // Projects, whitens and L2-normalises.
  std::vector<float> Apply(const std::vector<float>& x) const;
  int OutputDimension() const { return static_cast<int>(projection.rows); }
};

}  // namespace proca
