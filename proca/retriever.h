// A retrieval index opened for localization: PROCA place codes, DenseVLAD
// or the thumbnail behind one interface (the method is the index's own,
// from `proca index`), with the re-ranking of PROCA's candidates by their
// aligned place maps.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mapping/map_store.h"
#include "retrieval/global_descriptor.h"
#include "retrieval/view_shift.h"

namespace proca {

class RetrievalIndex;

// One reference image a search returned.
struct RetrievedImage {
  std::string name;  // the map image's name
  float score = 0;   // cosine similarity (codes are unit vectors)
};

class Retriever {
 public:
  // Opens an index folder. `reference_images` is the folder the map's
  // reference images are in: re-ranking reads a reference's image when
  // the index does not keep its place map (`proca index --rerank-maps`).
  // Throws InputError for a missing or corrupt index.
  static Retriever Load(const std::filesystem::path& index, const std::filesystem::path& reference_images = {});
  ~Retriever();
  Retriever(Retriever&&) noexcept;
  Retriever& operator=(Retriever&&) noexcept;

  // Where the map's reference images are, if not given to Load.
  void SetReferenceImages(const std::filesystem::path& folder) { reference_images_ = folder; }
  const std::filesystem::path& path() const { return path_; }
  const std::string& Method() const;  // "proca", "densevlad" or "tiny"
  int Dimension() const;
  // Whether the first candidates can be re-ranked (PROCA's codes keep an image layout).
  bool CanRerank() const;
  // Whether the references' place maps are kept with the index.
  bool KeepsRerankMaps() const;
  // The references the index holds, and each one's code (a row per name).
  const std::vector<std::string>& ReferenceNames() const;
  const std::vector<std::vector<float>>& ReferenceCodes() const;
  // Throws InputError unless the index was built for `map`.
  void CheckBuiltFor(const ReferenceMap& map) const;

  // The image's global code (Dimension() floats, unit length). Throws
  // InputError naming the file for an unreadable image.
  std::vector<float> Encode(const std::filesystem::path& image) const;
  // An image in memory (GlobalDescriptor::Encode's note on grey methods);
  // `shift_columns`, when given, gets its re-ranking map for RerankOrder.
  std::vector<float> Encode(const ColorImage& image, std::vector<float>* shift_columns = nullptr) const;
  // The k most similar references, best first; `camera` non-empty keeps
  // that camera's references only.
  std::vector<RetrievedImage> Search(const std::vector<float>& code, int k, const std::string& camera = "") const;
  // The positions of `candidates` (map image indices, best first) in their
  // re-ranked order (ShiftAlignedOrder), and in `measured` each one's view
  // shift against the query's in the candidates' order. The query must be
  // the image last given to Encode.
  std::vector<std::size_t> RerankOrder(const std::filesystem::path& query, const ReferenceMap& map,
                                       const std::vector<std::uint32_t>& candidates,
                                       const ShiftRerankOptions& options,
                                       std::vector<std::optional<ViewShift>>* measured) const;
  // The same for a query whose re-ranking map Encode(image, &query_columns)
  // gave: nothing is kept between calls, so threads may share the retriever.
  std::vector<std::size_t> RerankOrder(const std::vector<float>& query_columns, const ReferenceMap& map,
                                       const std::vector<std::uint32_t>& candidates,
                                       const ShiftRerankOptions& options,
                                       std::vector<std::optional<ViewShift>>* measured) const;

  const RetrievalIndex& index() const { return *index_; }

 private:
  Retriever() = default;
  // The candidates' images (with their index rows) and camera centres.
  void ShiftCandidates(const ReferenceMap& map, const std::vector<std::uint32_t>& candidates,
                       std::vector<ShiftCandidate>* images, std::vector<Eigen::Vector3d>* centres) const;
  std::filesystem::path path_, reference_images_;
  std::unique_ptr<RetrievalIndex> index_;
  std::map<std::string, std::ptrdiff_t> row_of_name_;  // each reference's row in the index
};

}  // namespace proca
