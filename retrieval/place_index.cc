#include "retrieval/place_index.h"

#include <cmath>
#include <map>
#include <unordered_set>

#include <faiss/IndexFlat.h>
#include <faiss/impl/IDSelector.h>

#include "geometry/input_error.h"

namespace proca {

struct PlaceIndex::Impl {
  explicit Impl(int d) : index(d) {}
  faiss::IndexFlatIP index;
  std::vector<std::string> names;
  std::unordered_set<std::string> name_set;
  // One membership bitmap per camera id, grown as references are added.
  std::map<std::string, std::vector<std::uint8_t>> camera_bitmaps;
  std::map<std::string, std::size_t> camera_counts;
};

PlaceIndex::PlaceIndex(int dimension) {
  if (dimension <= 0) throw InputError("descriptor dimension must be positive");
  impl_ = std::make_unique<Impl>(dimension);
}
PlaceIndex::~PlaceIndex() = default;
PlaceIndex::PlaceIndex(PlaceIndex&&) noexcept = default;
PlaceIndex& PlaceIndex::operator=(PlaceIndex&&) noexcept = default;

int PlaceIndex::dimension() const { return static_cast<int>(impl_->index.d); }
std::size_t PlaceIndex::size() const { return impl_->names.size(); }

void PlaceIndex::Add(const std::string& name, const std::string& camera_id,
                     const float* descriptor) {
  for (int i = 0; i < dimension(); ++i) {
    if (!std::isfinite(descriptor[i])) {
      throw InputError("descriptor of '" + name + "' is not finite");
    }
  }
  if (!impl_->name_set.insert(name).second) {
    throw InputError("reference image '" + name + "' added twice");
  }
  const std::size_t id = impl_->names.size();
  impl_->index.add(1, descriptor);
  impl_->names.push_back(name);
  std::vector<std::uint8_t>& bits = impl_->camera_bitmaps[camera_id];
  bits.resize(id / 8 + 1, 0);
  bits[id / 8] |= static_cast<std::uint8_t>(1u << (id % 8));
  ++impl_->camera_counts[camera_id];
}

std::vector<RetrievalHit> PlaceIndex::Search(const float* query, int k,
                                             const std::string& camera_id) const {
  if (k <= 0) throw InputError("top-k must be positive");
  std::size_t available = size();
  faiss::SearchParameters params;
  std::unique_ptr<faiss::IDSelectorBitmap> selector;
  if (!camera_id.empty()) {
    const auto it = impl_->camera_bitmaps.find(camera_id);
    if (it == impl_->camera_bitmaps.end()) return {};
    // FAISS takes the bitmap's size in bytes, not bits.
    selector = std::make_unique<faiss::IDSelectorBitmap>(it->second.size(), it->second.data());
    params.sel = selector.get();
    available = impl_->camera_counts.at(camera_id);
  }
  const auto kk = static_cast<faiss::Index::idx_t>(std::min<std::size_t>(k, available));
  if (kk == 0) return {};
  std::vector<float> scores(kk);
  std::vector<faiss::Index::idx_t> labels(kk);
  impl_->index.search(1, query, kk, scores.data(), labels.data(), &params);
  std::vector<RetrievalHit> hits;
  for (faiss::Index::idx_t i = 0; i < kk; ++i) {
    if (labels[i] < 0) continue;  // FAISS pads with -1 when it finds fewer
    const auto ref = static_cast<std::size_t>(labels[i]);
    hits.push_back({ref, impl_->names[ref], scores[i]});
  }
  return hits;
}

}  // namespace proca
