#include "retrieval/inner_product_scan.h"

#include <algorithm>

#include <faiss/utils/fp16.h>
#include <omp.h>

#if defined(__x86_64__)
#include <cpuid.h>
#include <immintrin.h>
#define PROCA_X86 1
#endif

namespace proca {
namespace {

using DotFn = float (*)(const float*, const float*, int);

#if PROCA_X86
float DotSse2(const float* a, const float* b, int d) {
  __m128 s0 = _mm_setzero_ps(), s1 = _mm_setzero_ps();
  int i = 0;
  for (; i + 8 <= d; i += 8) {
    s0 = _mm_add_ps(s0, _mm_mul_ps(_mm_loadu_ps(a + i), _mm_loadu_ps(b + i)));
    s1 = _mm_add_ps(s1, _mm_mul_ps(_mm_loadu_ps(a + i + 4), _mm_loadu_ps(b + i + 4)));
  }
  alignas(16) float lanes[4];
  _mm_store_ps(lanes, _mm_add_ps(s0, s1));
  float s = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
  for (; i < d; ++i) s += a[i] * b[i];
  return s;
}

// Compiled for AVX2/FMA in this function only and called only after the
// CPU says it has them.
__attribute__((target("avx2,fma"))) float DotAvx2(const float* a, const float* b, int d) {
  __m256 s0 = _mm256_setzero_ps(), s1 = _mm256_setzero_ps(), s2 = _mm256_setzero_ps(), s3 = _mm256_setzero_ps();
  int i = 0;
  for (; i + 32 <= d; i += 32) {
    s0 = _mm256_fmadd_ps(_mm256_loadu_ps(a + i), _mm256_loadu_ps(b + i), s0);
    s1 = _mm256_fmadd_ps(_mm256_loadu_ps(a + i + 8), _mm256_loadu_ps(b + i + 8), s1);
    s2 = _mm256_fmadd_ps(_mm256_loadu_ps(a + i + 16), _mm256_loadu_ps(b + i + 16), s2);
    s3 = _mm256_fmadd_ps(_mm256_loadu_ps(a + i + 24), _mm256_loadu_ps(b + i + 24), s3);
  }
  for (; i + 8 <= d; i += 8) s0 = _mm256_fmadd_ps(_mm256_loadu_ps(a + i), _mm256_loadu_ps(b + i), s0);
  const __m256 s = _mm256_add_ps(_mm256_add_ps(s0, s1), _mm256_add_ps(s2, s3));
  __m128 h = _mm_add_ps(_mm256_castps256_ps128(s), _mm256_extractf128_ps(s, 1));
  h = _mm_add_ps(h, _mm_movehl_ps(h, h));
  h = _mm_add_ss(h, _mm_shuffle_ps(h, h, 1));
  float r = _mm_cvtss_f32(h);
  for (; i < d; ++i) r += a[i] * b[i];
  return r;
}

// Half-precision rows: F16C converts eight halves per instruction.
__attribute__((target("avx2,fma,f16c"))) float DotHalfAvx2(const std::uint16_t* a, const float* b, int d) {
  __m256 s0 = _mm256_setzero_ps(), s1 = _mm256_setzero_ps();
  int i = 0;
  for (; i + 16 <= d; i += 16) {
    const __m256 a0 = _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(a + i)));
    const __m256 a1 = _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(a + i + 8)));
    s0 = _mm256_fmadd_ps(a0, _mm256_loadu_ps(b + i), s0);
    s1 = _mm256_fmadd_ps(a1, _mm256_loadu_ps(b + i + 8), s1);
  }
  const __m256 s = _mm256_add_ps(s0, s1);
  __m128 h = _mm_add_ps(_mm256_castps256_ps128(s), _mm256_extractf128_ps(s, 1));
  h = _mm_add_ps(h, _mm_movehl_ps(h, h));
  h = _mm_add_ss(h, _mm_shuffle_ps(h, h, 1));
  float r = _mm_cvtss_f32(h);
  for (; i < d; ++i) r += faiss::decode_fp16(a[i]) * b[i];
  return r;
}

bool HasAvx2() { return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"); }
// Clang's __builtin_cpu_supports knows no "f16c": read CPUID leaf 1 directly.
bool HasF16c() {
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  return HasAvx2() && __get_cpuid(1, &eax, &ebx, &ecx, &edx) && (ecx & bit_F16C) != 0;
}
#else
float DotPortable(const float* a, const float* b, int d) {
  float s = 0;
  for (int i = 0; i < d; ++i) s += a[i] * b[i];
  return s;
}
#endif

float DotHalfPortable(const std::uint16_t* a, const float* b, int d) {
  float s = 0;
  for (int i = 0; i < d; ++i) s += faiss::decode_fp16(a[i]) * b[i];
  return s;
}

using DotHalfFn = float (*)(const std::uint16_t*, const float*, int);

DotHalfFn PickHalfKernel() {
#if PROCA_X86
  return HasF16c() ? DotHalfAvx2 : DotHalfPortable;
#else
  return DotHalfPortable;
#endif
}

DotFn PickKernel() {
#if PROCA_X86
  return HasAvx2() ? DotAvx2 : DotSse2;
#else
  return DotPortable;
#endif
}

const DotFn kDot = PickKernel();
const DotHalfFn kDotHalf = PickHalfKernel();

// Heap order: the worst hit on top (lower score, or equal score and higher row).
bool Better(const ScanHit& a, const ScanHit& b) { return a.score > b.score || (a.score == b.score && a.row < b.row); }

void Offer(std::vector<ScanHit>& heap, std::size_t k, const ScanHit& h) {
  if (heap.size() < k) {
    heap.push_back(h);
    std::push_heap(heap.begin(), heap.end(), Better);
  } else if (Better(h, heap.front())) {
    std::pop_heap(heap.begin(), heap.end(), Better);
    heap.back() = h;
    std::push_heap(heap.begin(), heap.end(), Better);
  }
}

}  // namespace

const char* InnerProductKernelName() {
#if PROCA_X86
  return HasAvx2() ? "avx2+fma" : "sse2";
#else
  return "portable";
#endif
}

namespace {

// The scan over rows of any element type; `dot(row)` scores one row.
template <typename Dot>
std::vector<ScanHit> ScanTopK(std::size_t n, int d, int k, const std::uint8_t* bitmap, std::size_t bitmap_bytes,
                              Dot dot) {
  if (n == 0 || k <= 0 || d <= 0) return {};
  const std::size_t kk = static_cast<std::size_t>(k);
  if (bitmap) n = std::min(n, bitmap_bytes * 8);
  // Threads only pay for themselves on a few MB of rows.
  const std::size_t values = n * static_cast<std::size_t>(d);
  const int threads = values >= (std::size_t{1} << 20) ? std::max(1, omp_get_max_threads()) : 1;
  std::vector<std::vector<ScanHit>> heaps(static_cast<std::size_t>(threads));
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (int t = 0; t < threads; ++t) {
    const std::size_t begin = n * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
    const std::size_t end = n * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(threads);
    std::vector<ScanHit>& heap = heaps[static_cast<std::size_t>(t)];
    heap.reserve(kk + 1);
    for (std::size_t r = begin; r < end; ++r) {
      if (bitmap && !((bitmap[r / 8] >> (r % 8)) & 1u)) continue;
      Offer(heap, kk, {r, dot(r)});
    }
  }
  std::vector<ScanHit> all;
  for (const auto& h : heaps) all.insert(all.end(), h.begin(), h.end());
  std::sort(all.begin(), all.end(), Better);
  if (all.size() > kk) all.resize(kk);
  return all;
}

}  // namespace

std::vector<ScanHit> InnerProductTopK(const float* rows, std::size_t n, int d, const float* query, int k,
                                      const std::uint8_t* bitmap, std::size_t bitmap_bytes) {
  const std::size_t stride = static_cast<std::size_t>(std::max(d, 0));
  return ScanTopK(n, d, k, bitmap, bitmap_bytes, [&](std::size_t r) { return kDot(rows + r * stride, query, d); });
}

std::vector<ScanHit> InnerProductTopKHalf(const std::uint16_t* rows, std::size_t n, int d, const float* query, int k,
                                          const std::uint8_t* bitmap, std::size_t bitmap_bytes) {
  const std::size_t stride = static_cast<std::size_t>(std::max(d, 0));
  return ScanTopK(n, d, k, bitmap, bitmap_bytes, [&](std::size_t r) { return kDotHalf(rows + r * stride, query, d); });
}

}  // namespace proca
