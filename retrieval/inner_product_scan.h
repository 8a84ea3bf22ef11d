// Exact top-k inner-product search of one query over a row-major matrix
// of float or half-precision rows: the search of the flat and flat16 indexes. Debian's FAISS is built for baseline
// SSE2 and scans a single query on one thread, which is compute-bound at
// about a third of the memory bandwidth; this scan picks an AVX2/FMA kernel
// at run time when the CPU has one (no -march flags: the rest of the build
// stays baseline) and splits the rows over the OpenMP threads.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace proca {

struct ScanHit {
  std::size_t row = 0;
  float score = 0;
};

// The k rows with the largest inner product with `query` (d floats), best
// first; ties go to the lower row. `bitmap`, when given, restricts the scan
// to rows whose bit (row % 8 of byte row / 8) is set; rows past its
// `bitmap_bytes` are out. Fewer than k hits when fewer rows qualify.
std::vector<ScanHit> InnerProductTopK(const float* rows, std::size_t n, int d, const float* query, int k,
                                      const std::uint8_t* bitmap = nullptr, std::size_t bitmap_bytes = 0);

// The same over rows of IEEE half-precision values (the `flat16` index's
// codes), converted as they are read.
std::vector<ScanHit> InnerProductTopKHalf(const std::uint16_t* rows, std::size_t n, int d, const float* query, int k,
                                          const std::uint8_t* bitmap = nullptr, std::size_t bitmap_bytes = 0);

// The float kernel in use: "avx2+fma", "sse2" or "portable" (bench labels).
const char* InnerProductKernelName();

}  // namespace proca
