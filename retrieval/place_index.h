// Top-k retrieval of reference images by descriptor similarity: an exact
// inner-product FAISS index (on L2-normalised descriptors, cosine
// similarity), optionally restricted to reference images taken by the same
// physical camera as the query, as the PROCA evaluation protocol does.
// FAISS stays behind this header.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace proca {

struct RetrievalHit {
  std::size_t reference = 0;  // position in the order references were added
  std::string name;
  float score = 0;  // inner product; higher is more similar
};

class PlaceIndex {
 public:
  explicit PlaceIndex(int dimension);
  ~PlaceIndex();
  PlaceIndex(PlaceIndex&&) noexcept;
  PlaceIndex& operator=(PlaceIndex&&) noexcept;

  int dimension() const;
  std::size_t size() const;

  // Adds one reference image; `descriptor` has dimension() floats. Throws
  // InputError for a non-finite descriptor or a repeated name.
  void Add(const std::string& name, const std::string& camera_id, const float* descriptor);

  // The k most similar references, best first (fewer if the index or the
  // camera group is smaller). An empty `camera_id` searches every reference;
  // otherwise only references with that camera id.
  std::vector<RetrievalHit> Search(const float* query, int k,
                                   const std::string& camera_id = "") const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace proca
