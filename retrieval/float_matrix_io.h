// Float matrices of learned retrieval parameters (vocabulary, PCA) as small
// binary files: a magic word, rows, columns, the floats, an FNV-1a checksum.
// Private to proca_retrieval.
#pragma once

#include <filesystem>
#include <vector>

namespace proca {

struct FloatMatrix {
  std::size_t rows = 0, cols = 0;
  std::vector<float> data;  // row-major
};

void WriteFloatMatrix(const std::filesystem::path& path, const FloatMatrix& m);  // atomic
// Throws InputError for a missing, truncated or corrupted file.
FloatMatrix ReadFloatMatrix(const std::filesystem::path& path);

}  // namespace proca
