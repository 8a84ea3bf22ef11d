// A map's retrieval index: every reference image encoded by one descriptor
// method, searchable top-k (cosine, optionally within one physical camera),
// saved as a folder with a manifest that names the map it belongs to.
//
//   INDEX/manifest.json     method, map fingerprint, dimension, images
//   INDEX/descriptor/       the method and its learned parameters
//   INDEX/descriptors.f32   one row per reference image
//   INDEX/index.faiss       the FAISS index, for types other than flat
//                           (flat is rebuilt exactly from the descriptors)
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "mapping/map_store.h"
#include "retrieval/global_descriptor.h"
#include "retrieval/place_index.h"

namespace proca {

class RetrievalIndex {
 public:
  // Encodes every reference image of `map`, read from `image_dir`.
  static RetrievalIndex Build(const ReferenceMap& map, const std::filesystem::path& image_dir,
                              const DescriptorOptions& options, const EncodeProgress& progress = {},
                              const PlaceIndexOptions& search = {});
  // Written next to `dir` and renamed into place: never half-written.
  // Replaces only an index of the same map (CheckOutput).
  void Save(const std::filesystem::path& dir) const;
  // Throws InputError unless `dir` is absent, an empty folder or a proca
  // index of the map with this fingerprint: an index never deletes what
  // proca did not write (a map folder, unrelated files, a regular file).
  static void CheckOutput(const std::filesystem::path& dir, const std::string& map_fingerprint);
  // Throws InputError for a missing or corrupt index.
  static RetrievalIndex Load(const std::filesystem::path& dir);

  // Throws InputError if the index was built for another map.
  void CheckBuiltFor(const ReferenceMap& map, const std::string& what) const;

  const GlobalDescriptor& descriptor() const { return *descriptor_; }
  const std::string& method() const { return method_; }
  std::size_t size() const { return names_.size(); }
  const std::vector<std::string>& names() const { return names_; }
  // The references' descriptors, a row per name.
  const std::vector<std::vector<float>>& descriptors() const { return descriptors_; }
  // The descriptor as stored in descriptors.f32.
  std::size_t BytesPerImage() const { return static_cast<std::size_t>(descriptor_->Dimension()) * sizeof(float); }
  // What the search structure holds per image (codes, links, ids).
  double IndexBytesPerImage() const { return index_->BytesPerReference(); }
  const PlaceIndexOptions& search_options() const { return index_->options(); }
  double encode_seconds() const { return encode_seconds_; }

  // Top-k reference images; `camera` non-empty keeps that camera's images.
  std::vector<RetrievalHit> Search(const std::vector<float>& query, int k, const std::string& camera = "") const;

 private:
  static RetrievalIndex LoadFolder(const std::filesystem::path& dir);
  void BuildSearch(const PlaceIndexOptions& options);
  void SaveInto(const std::filesystem::path& partial) const;

  std::string method_, map_fingerprint_;
  std::unique_ptr<GlobalDescriptor> descriptor_;
  std::vector<std::string> names_, cameras_;
  std::vector<std::vector<float>> descriptors_;
  std::shared_ptr<PlaceIndex> index_;
  double encode_seconds_ = 0;
};

}  // namespace proca
