// Top-k retrieval of reference images by descriptor similarity: a FAISS
// inner-product index (on L2-normalised descriptors, cosine similarity),
// optionally restricted to reference images taken by the same physical
// camera as the query, as the PROCA evaluation protocol does. FAISS stays
// behind this header.
//
// Index types: `flat` (exact, float32; the default), `flat16` (exact search
// over float16 codes, half the memory), `hnsw` (graph, approximate, for
// large maps) and `ivfpq` (inverted lists of product-quantised codes,
// approximate and compact; trained on the references themselves).
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace proca {

struct RetrievalHit {
  std::size_t reference = 0;  // position in the order references were added
  std::string name;
  float score = 0;  // inner product; higher is more similar
};

// How the references' codes are stored and searched.
enum class IndexType {
  kFlat,    // float32, exact
  kFlat16,  // float16, exact over the halved codes
  kHnsw,    // FAISS's HNSW graph over float32 (approximate)
  kIvfPq,   // FAISS's inverted lists of product-quantised codes (approximate, compact)
};
// "flat", "flat16", "hnsw", "ivfpq" (--index-type, an index's manifest).
std::string_view NameOf(IndexType type);
// Throws InputError naming the known types for another name.
IndexType IndexTypeNamed(const std::string& name);
std::vector<std::string> IndexTypeNames();

struct PlaceIndexOptions {
  IndexType type = IndexType::kFlat;
  int hnsw_m = 32;               // graph degree
  int hnsw_ef_construction = 80;
  int hnsw_ef_search = 128;      // raised to k when k is larger
  int ivf_lists = 0;             // 0: about 4·sqrt(N), at least 39 training vectors per list
  int pq_bytes = 0;              // 0: the largest of 64, 32, 16, 8, 4 that divides the dimension and is <= d/2
  int ivf_probes = 16;
};

// "flat, flat16, hnsw, ivfpq", for help texts and errors.
std::string KnownIndexTypes();

class PlaceIndex {
 public:
  explicit PlaceIndex(int dimension, const PlaceIndexOptions& options = {});
  ~PlaceIndex();
  PlaceIndex(PlaceIndex&&) noexcept;
  PlaceIndex& operator=(PlaceIndex&&) noexcept;

  int dimension() const;
  std::size_t size() const;
  const PlaceIndexOptions& options() const;

  // Adds one reference image; `descriptor` has dimension() floats. Throws
  // InputError for a non-finite descriptor or a repeated name. `ivfpq` and
  // `hnsw` keep them until Finish() (training; a parallel batch insert).
  void Add(const std::string& name, const std::string& camera_id, const float* descriptor);
  // Trains the index where its type needs it and adds what Add() kept; a
  // no-op for flat and flat16. Throws InputError when there are too few
  // references to train on.
  void Finish();

  // The k most similar references, best first (fewer if the index or the
  // camera group is smaller). An empty `camera_id` searches every reference;
  // otherwise only references with that camera id (approximate types search
  // wider until k of that camera are found).
  std::vector<RetrievalHit> Search(const float* query, int k,
                                   const std::string& camera_id = "") const;

  // The FAISS index as FAISS writes it (`faiss::write_index`), written to a
  // temporary name and renamed. Load() reads it back for the same names and
  // cameras, in the order they were added; searches then return exactly
  // what they returned before saving.
  void Save(const std::filesystem::path& file) const;
  static PlaceIndex Load(const std::filesystem::path& file, const PlaceIndexOptions& options,
                         const std::vector<std::string>& names, const std::vector<std::string>& camera_ids);
  // Bytes the index holds per reference (codes, graph links, ids), from its
  // serialised size.
  double BytesPerReference() const;

 private:
  struct Impl;
  explicit PlaceIndex(std::unique_ptr<Impl> impl);
  void AddName(const std::string& name, const std::string& camera_id);
  std::unique_ptr<Impl> impl_;
};

}  // namespace proca
