#include "proca/retriever.h"

#include "core/input_error.h"
#include "retrieval/retrieval_index.h"

namespace proca {

Retriever Retriever::Load(const std::filesystem::path& index, const std::filesystem::path& reference_images) {
  Retriever r;
  r.path_ = index;
  r.reference_images_ = reference_images;
  r.index_ = std::make_unique<RetrievalIndex>(RetrievalIndex::Load(index));
  for (std::size_t row = 0; row < r.index_->names().size(); ++row) {
    r.row_of_name_.emplace(r.index_->names()[row], static_cast<std::ptrdiff_t>(row));
  }
  return r;
}

Retriever::~Retriever() = default;
Retriever::Retriever(Retriever&&) noexcept = default;
Retriever& Retriever::operator=(Retriever&&) noexcept = default;

const std::string& Retriever::Method() const { return index_->method(); }
int Retriever::Dimension() const { return index_->descriptor().Dimension(); }
bool Retriever::CanRerank() const { return index_->descriptor().MeasuresViewShift(); }
bool Retriever::KeepsRerankMaps() const { return index_->descriptor().KeepsRerankMaps(); }

const std::vector<std::string>& Retriever::ReferenceNames() const { return index_->names(); }
const std::vector<std::vector<float>>& Retriever::ReferenceCodes() const { return index_->descriptors(); }

void Retriever::CheckBuiltFor(const ReferenceMap& map) const {
  index_->CheckBuiltFor(map, "index " + path_.string());
}

std::vector<float> Retriever::Encode(const std::filesystem::path& image) const {
  return index_->descriptor().Encode(image);
}

std::vector<RetrievedImage> Retriever::Search(const std::vector<float>& code, int k, const std::string& camera) const {
  std::vector<RetrievedImage> out;
  for (const RetrievalHit& h : index_->Search(code, k, camera)) out.push_back({h.name, h.score});
  return out;
}

std::vector<float> Retriever::Encode(const ColorImage& image, std::vector<float>* shift_columns) const {
  return index_->descriptor().Encode(image, shift_columns);
}

void Retriever::ShiftCandidates(const ReferenceMap& map, const std::vector<std::uint32_t>& candidates,
                                std::vector<ShiftCandidate>* images, std::vector<Eigen::Vector3d>* centres) const {
  for (const std::uint32_t c : candidates) {
    const MapImage& im = map.images.at(c);
    const auto row = row_of_name_.find(im.name);
    images->push_back({reference_images_ / im.name, row == row_of_name_.end() ? -1 : row->second});
    centres->push_back(im.pose.Center());
  }
}

std::vector<std::size_t> Retriever::RerankOrder(const std::filesystem::path& query, const ReferenceMap& map,
                                                const std::vector<std::uint32_t>& candidates,
                                                const ShiftRerankOptions& options,
                                                std::vector<std::optional<ViewShift>>* measured) const {
  std::vector<ShiftCandidate> images;
  std::vector<Eigen::Vector3d> centres;
  ShiftCandidates(map, candidates, &images, &centres);
  return ShiftAlignedOrder(index_->descriptor(), query, images, centres, options, measured);
}

std::vector<std::size_t> Retriever::RerankOrder(const std::vector<float>& query_columns, const ReferenceMap& map,
                                                const std::vector<std::uint32_t>& candidates,
                                                const ShiftRerankOptions& options,
                                                std::vector<std::optional<ViewShift>>* measured) const {
  std::vector<ShiftCandidate> images;
  std::vector<Eigen::Vector3d> centres;
  ShiftCandidates(map, candidates, &images, &centres);
  return ShiftAlignedOrder(index_->descriptor(), query_columns, images, centres, options, measured);
}

}  // namespace proca
