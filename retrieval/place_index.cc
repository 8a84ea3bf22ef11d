#include "retrieval/place_index.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_set>

#include <faiss/IndexFlat.h>
#include <faiss/IndexHNSW.h>
#include <faiss/IndexIVFPQ.h>
#include <faiss/IndexScalarQuantizer.h>
#include <faiss/impl/FaissException.h>
#include <faiss/impl/io.h>
#include <faiss/index_io.h>

#include "core/enum_names.h"
#include "core/input_error.h"
#include "retrieval/inner_product_scan.h"

namespace proca {

namespace fs = std::filesystem;
using idx_t = faiss::Index::idx_t;

struct PlaceIndex::Impl {
  PlaceIndexOptions options;
  int d = 0;
  std::unique_ptr<faiss::Index> index;
  std::vector<float> pending;  // ivfpq: descriptors kept until Finish()
  std::vector<std::string> names;
  std::unordered_set<std::string> name_set;
  std::vector<std::string> cameras;
  // One membership bitmap per camera id, grown as references are added.
  std::map<std::string, std::vector<std::uint8_t>> camera_bitmaps;
  std::map<std::string, std::size_t> camera_counts;
};

namespace {

constexpr std::pair<IndexType, const char*> kIndexTypeNames[] = {
    {IndexType::kFlat, "flat"},
    {IndexType::kFlat16, "flat16"},
    {IndexType::kHnsw, "hnsw"},
    {IndexType::kIvfPq, "ivfpq"},
};

}  // namespace

std::string_view NameOf(IndexType type) { return NameIn(kIndexTypeNames, type); }

std::vector<std::string> IndexTypeNames() { return NamesIn(kIndexTypeNames); }

std::string KnownIndexTypes() { return KnownNamesIn(kIndexTypeNames); }

IndexType IndexTypeNamed(const std::string& name) {
  if (const std::optional<IndexType> t = ValueNamed(kIndexTypeNames, name)) return *t;
  throw InputError("unknown index type '" + name + "' (known: " + KnownIndexTypes() + ")");
}

namespace {

std::unique_ptr<faiss::Index> MakeIndex(int d, const PlaceIndexOptions& options) {
  switch (options.type) {
    case IndexType::kFlat: return std::make_unique<faiss::IndexFlatIP>(d);
    case IndexType::kFlat16:
      return std::make_unique<faiss::IndexScalarQuantizer>(d, faiss::ScalarQuantizer::QT_fp16,
                                                           faiss::METRIC_INNER_PRODUCT);
    case IndexType::kHnsw: {
      if (options.hnsw_m < 2) throw InputError("hnsw: M must be at least 2");
      auto h = std::make_unique<faiss::IndexHNSWFlat>(d, options.hnsw_m, faiss::METRIC_INNER_PRODUCT);
      h->hnsw.efConstruction = std::max(options.hnsw_ef_construction, options.hnsw_m);
      h->hnsw.efSearch = std::max(options.hnsw_ef_search, 1);
      return h;
    }
    case IndexType::kIvfPq: return nullptr;  // made in Finish(), when N is known
  }
  throw std::logic_error("MakeIndex: unknown IndexType");
}

int PqBytes(int d, int requested) {
  if (requested > 0) {
    if (d % requested != 0) {
      throw InputError("ivfpq: --pq-bytes " + std::to_string(requested) + " must divide the dimension " +
                       std::to_string(d));
    }
    return requested;
  }
  for (int m : {64, 32, 16, 8, 4}) {
    if (d % m == 0 && m <= d / 2) return m;
  }
  throw InputError("ivfpq: dimension " + std::to_string(d) + " has no product-quantiser split; give --pq-bytes");
}

}  // namespace

PlaceIndex::PlaceIndex(int dimension, const PlaceIndexOptions& options) {
  if (dimension <= 0) throw InputError("descriptor dimension must be positive");
  impl_ = std::make_unique<Impl>();
  impl_->options = options;
  impl_->d = dimension;
  impl_->index = MakeIndex(dimension, options);
}
PlaceIndex::PlaceIndex(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PlaceIndex::~PlaceIndex() = default;
PlaceIndex::PlaceIndex(PlaceIndex&&) noexcept = default;
PlaceIndex& PlaceIndex::operator=(PlaceIndex&&) noexcept = default;

int PlaceIndex::dimension() const { return impl_->d; }
std::size_t PlaceIndex::size() const { return impl_->names.size(); }
const PlaceIndexOptions& PlaceIndex::options() const { return impl_->options; }

void PlaceIndex::AddName(const std::string& name, const std::string& camera_id) {
  if (!impl_->name_set.insert(name).second) {
    throw InputError("reference image '" + name + "' added twice");
  }
  const std::size_t id = impl_->names.size();
  impl_->names.push_back(name);
  impl_->cameras.push_back(camera_id);
  std::vector<std::uint8_t>& bits = impl_->camera_bitmaps[camera_id];
  bits.resize(id / 8 + 1, 0);
  bits[id / 8] |= static_cast<std::uint8_t>(1u << (id % 8));
  ++impl_->camera_counts[camera_id];
}

void PlaceIndex::Add(const std::string& name, const std::string& camera_id, const float* descriptor) {
  for (int i = 0; i < dimension(); ++i) {
    if (!std::isfinite(descriptor[i])) {
      throw InputError("descriptor of '" + name + "' is not finite");
    }
  }
  if (impl_->name_set.count(name)) throw InputError("reference image '" + name + "' added twice");
  // HNSW inserts a batch in parallel and one vector at a time serially:
  // keep its descriptors for Finish() like the types that train.
  if (impl_->index && impl_->index->is_trained && impl_->options.type != IndexType::kHnsw) {
    impl_->index->add(1, descriptor);
  } else {
    impl_->pending.insert(impl_->pending.end(), descriptor, descriptor + dimension());
  }
  AddName(name, camera_id);
}

void PlaceIndex::Finish() {
  if (impl_->pending.empty()) return;
  const auto n = static_cast<idx_t>(impl_->pending.size() / static_cast<std::size_t>(impl_->d));
  const PlaceIndexOptions& options = impl_->options;
  if (impl_->index) {  // hnsw, or a type that trains without parameters of ours
    if (!impl_->index->is_trained) impl_->index->train(n, impl_->pending.data());
    impl_->index->add(n, impl_->pending.data());
    impl_->pending.clear();
    return;
  }
  const int m = PqBytes(impl_->d, options.pq_bytes);
  // 8-bit codes: 256 centroids per sub-quantiser, which k-means cannot
  // train on fewer points; FAISS wants 39 per list for the coarse one.
  constexpr idx_t kCodebook = 256;
  if (n < kCodebook) {
    throw InputError("ivfpq needs at least " + std::to_string(kCodebook) + " reference images to train its codebooks (" +
                     std::to_string(n) + " here); use --index-type flat or hnsw");
  }
  int lists = options.ivf_lists > 0 ? options.ivf_lists
                                     : static_cast<int>(std::lround(4 * std::sqrt(static_cast<double>(n))));
  lists = static_cast<int>(std::clamp<idx_t>(lists, 1, std::max<idx_t>(1, n / 39)));
  try {
    auto quantizer = new faiss::IndexFlatIP(impl_->d);
    auto ivf = std::make_unique<faiss::IndexIVFPQ>(quantizer, impl_->d, lists, m, 8, faiss::METRIC_INNER_PRODUCT);
    ivf->own_fields = true;
    ivf->nprobe = static_cast<std::size_t>(std::clamp(options.ivf_probes, 1, lists));
    ivf->train(n, impl_->pending.data());
    ivf->add(n, impl_->pending.data());
    impl_->index = std::move(ivf);
  } catch (const faiss::FaissException& e) {
    throw InputError(std::string("ivfpq: FAISS could not train the index: ") + e.what());
  }
  impl_->pending.clear();
  impl_->pending.shrink_to_fit();
}

std::vector<RetrievalHit> PlaceIndex::Search(const float* query, int k, const std::string& camera_id) const {
  if (k <= 0) throw InputError("top-k must be positive");
  if (!impl_->pending.empty() || !impl_->index) {
    throw std::logic_error("PlaceIndex::Search before Finish() on an index that needs training");
  }
  std::size_t available = size();
  const std::vector<std::uint8_t>* bits = nullptr;
  if (!camera_id.empty()) {
    const auto it = impl_->camera_bitmaps.find(camera_id);
    if (it == impl_->camera_bitmaps.end()) return {};
    bits = &it->second;
    available = impl_->camera_counts.at(camera_id);
  }
  const std::size_t want = std::min<std::size_t>(static_cast<std::size_t>(k), available);
  if (want == 0) return {};
  auto in_group = [&](idx_t id) {
    return !bits || ((*bits)[static_cast<std::size_t>(id) / 8] >> (id % 8) & 1u) != 0;
  };

  auto run = [&](idx_t kk, const faiss::SearchParameters* params) {
    std::vector<float> scores(static_cast<std::size_t>(kk));
    std::vector<idx_t> labels(static_cast<std::size_t>(kk));
    if (auto* h = dynamic_cast<faiss::IndexHNSW*>(impl_->index.get())) {
      h->hnsw.efSearch = std::max<int>(impl_->options.hnsw_ef_search, static_cast<int>(kk));
    }
    impl_->index->search(1, query, kk, scores.data(), labels.data(), params);
    std::vector<RetrievalHit> hits;
    for (idx_t i = 0; i < kk && hits.size() < want; ++i) {
      if (labels[static_cast<std::size_t>(i)] < 0 || !in_group(labels[static_cast<std::size_t>(i)])) continue;
      const auto ref = static_cast<std::size_t>(labels[static_cast<std::size_t>(i)]);
      hits.push_back({ref, impl_->names[ref], scores[static_cast<std::size_t>(i)]});
    }
    return hits;
  };

  // Exact types: FAISS holds the vectors, the scan reads them in place
  // (inner_product_scan.h says why FAISS's own search is not used here).
  if (impl_->options.type == IndexType::kFlat || impl_->options.type == IndexType::kFlat16) {
    const std::uint8_t* bitmap = bits ? bits->data() : nullptr;
    const std::size_t bitmap_bytes = bits ? bits->size() : 0;
    const std::vector<ScanHit> scan =
        impl_->options.type == IndexType::kFlat
            ? InnerProductTopK(static_cast<const faiss::IndexFlat*>(impl_->index.get())->get_xb(), size(),
                               impl_->d, query, static_cast<int>(want), bitmap, bitmap_bytes)
            : InnerProductTopKHalf(
                  reinterpret_cast<const std::uint16_t*>(
                      static_cast<const faiss::IndexScalarQuantizer*>(impl_->index.get())->codes.data()),
                  size(), impl_->d, query, static_cast<int>(want), bitmap, bitmap_bytes);
    std::vector<RetrievalHit> hits;
    for (const ScanHit& h : scan) hits.push_back({h.row, impl_->names[h.row], h.score});
    return hits;
  }
  // The other types take no selector in FAISS 1.7.3: search wider and keep
  // the camera's references until there are enough.
  idx_t kk = static_cast<idx_t>(bits ? want * 2 * impl_->camera_counts.size() : want);
  for (;;) {
    kk = std::min<idx_t>(kk, static_cast<idx_t>(size()));
    std::vector<RetrievalHit> hits = run(kk, nullptr);
    if (hits.size() >= want || kk == static_cast<idx_t>(size())) return hits;
    kk *= 2;
  }
}

void PlaceIndex::Save(const fs::path& file) const {
  if (!impl_->pending.empty() || !impl_->index) throw std::logic_error("PlaceIndex::Save before Finish()");
  const fs::path tmp = file.string() + ".partial";
  try {
    faiss::write_index(impl_->index.get(), tmp.string().c_str());
  } catch (const faiss::FaissException& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw InputError::InFile(file.string(), std::string("cannot write the FAISS index: ") + e.what());
  }
  fs::rename(tmp, file);
}

PlaceIndex PlaceIndex::Load(const fs::path& file, const PlaceIndexOptions& options,
                            const std::vector<std::string>& names, const std::vector<std::string>& camera_ids) {
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  try {
    impl->index.reset(faiss::read_index(file.string().c_str()));
  } catch (const faiss::FaissException& e) {
    throw InputError::InFile(file.string(), "not a readable FAISS index");
  }
  impl->d = static_cast<int>(impl->index->d);
  if (impl->index->ntotal != static_cast<idx_t>(names.size()) || names.size() != camera_ids.size()) {
    throw InputError::InFile(file.string(), "holds " + std::to_string(impl->index->ntotal) +
                                                " vectors, the manifest " + std::to_string(names.size()) + " images");
  }
  // The searches read the exact types' storage directly: the file must hold
  // the type the manifest names.
  const faiss::Index* loaded = impl->index.get();
  const auto* sq = dynamic_cast<const faiss::IndexScalarQuantizer*>(loaded);
  bool type_matches = false;
  switch (options.type) {
    case IndexType::kFlat: type_matches = dynamic_cast<const faiss::IndexFlatIP*>(loaded) != nullptr; break;
    case IndexType::kFlat16:
      type_matches = sq && sq->sq.qtype == faiss::ScalarQuantizer::QT_fp16 &&
                     sq->code_size == 2 * static_cast<std::size_t>(loaded->d);
      break;
    case IndexType::kHnsw: type_matches = dynamic_cast<const faiss::IndexHNSWFlat*>(loaded) != nullptr; break;
    case IndexType::kIvfPq: type_matches = dynamic_cast<const faiss::IndexIVFPQ*>(loaded) != nullptr; break;
  }
  if (!type_matches) {
    throw InputError::InFile(file.string(),
                             "does not hold a FAISS index of type '" + std::string(NameOf(options.type)) + "'");
  }
  if (auto* ivf = dynamic_cast<faiss::IndexIVF*>(impl->index.get())) {
    ivf->nprobe = static_cast<std::size_t>(std::clamp<int>(options.ivf_probes, 1, static_cast<int>(ivf->nlist)));
  }
  PlaceIndex index(std::move(impl));
  for (std::size_t i = 0; i < names.size(); ++i) index.AddName(names[i], camera_ids[i]);
  return index;
}

double PlaceIndex::BytesPerReference() const {
  if (!impl_->index || size() == 0) return 0;
  faiss::VectorIOWriter w;
  faiss::write_index(impl_->index.get(), &w);
  return static_cast<double>(w.data.size()) / static_cast<double>(size());
}

}  // namespace proca
