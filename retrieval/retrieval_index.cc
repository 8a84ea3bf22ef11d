#include "retrieval/retrieval_index.h"

#include <chrono>
#include <fstream>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "core/input_error.h"
#include "core/output_lock.h"
#include "core/text_io.h"
#include "retrieval/float_matrix_io.h"

namespace proca {

namespace fs = std::filesystem;

RetrievalIndex RetrievalIndex::Build(const ReferenceMap& map, const fs::path& image_dir,
                                     const DescriptorOptions& options, const EncodeProgress& progress,
                                     const PlaceIndexOptions& search) {
  if (map.images.empty()) throw InputError("the map has no reference images to index");
  RetrievalIndex r;
  std::vector<fs::path> paths;
  for (const MapImage& im : map.images) {
    paths.push_back(image_dir / im.name);
    r.names_.push_back(im.name);
    r.cameras_.push_back(map.cameras.at(im.camera).key);
  }
  const auto t0 = std::chrono::steady_clock::now();
  r.descriptor_ = TrainGlobalDescriptor(options, paths, &r.descriptors_, progress);
  r.encode_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.method_ = r.descriptor_->Method();
  r.map_fingerprint_ = MapFingerprint(map);
  r.BuildSearch(search);
  return r;
}

void RetrievalIndex::BuildSearch(const PlaceIndexOptions& options) {
  index_ = std::make_shared<PlaceIndex>(descriptor_->Dimension(), options);
  for (std::size_t i = 0; i < names_.size(); ++i) index_->Add(names_[i], cameras_[i], descriptors_[i].data());
  index_->Finish();
}

namespace {

nlohmann::json SearchJson(const PlaceIndexOptions& options) {
  return {{"type", NameOf(options.type)}, {"hnsw_m", options.hnsw_m}, {"hnsw_ef_construction", options.hnsw_ef_construction},
          {"hnsw_ef_search", options.hnsw_ef_search}, {"ivf_lists", options.ivf_lists}, {"pq_bytes", options.pq_bytes},
          {"ivf_probes", options.ivf_probes}};
}

// Throws InputError (bare; the caller names the file) for an unknown type.
PlaceIndexOptions SearchFromJson(const nlohmann::json& j) {
  PlaceIndexOptions options;
  const std::string type = j.value("type", std::string(NameOf(options.type)));
  try {
    options.type = IndexTypeNamed(type);
  } catch (const InputError&) {
    throw InputError("search type \"" + type + "\" is not one of " + KnownIndexTypes());
  }
  options.hnsw_m = j.value("hnsw_m", options.hnsw_m);
  options.hnsw_ef_construction = j.value("hnsw_ef_construction", options.hnsw_ef_construction);
  options.hnsw_ef_search = j.value("hnsw_ef_search", options.hnsw_ef_search);
  options.ivf_lists = j.value("ivf_lists", options.ivf_lists);
  options.pq_bytes = j.value("pq_bytes", options.pq_bytes);
  options.ivf_probes = j.value("ivf_probes", options.ivf_probes);
  return options;
}

}  // namespace

void RetrievalIndex::CheckOutput(const fs::path& dir, const std::string& map_fingerprint) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return;
  if (!fs::is_directory(dir, ec)) {
    throw InputError::InFile(dir.string(), "exists and is not a folder; choose another --out for the index");
  }
  if (fs::is_empty(dir, ec)) return;
  const fs::path manifest = dir / "manifest.json";
  std::ifstream in(manifest);
  const nlohmann::json j = in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
  // Compared as JSON values: value() would throw on a field of another type.
  if (!j.is_object() || !j.contains("format") || j["format"] != "proca-index") {
    throw InputError::InFile(dir.string(),
                             "exists and is not a proca index (no index manifest.json); proca will not replace "
                             "it — choose another --out or remove it yourself");
  }
  if (!j.contains("map_fingerprint") || j["map_fingerprint"] != map_fingerprint) {
    throw InputError::InFile(dir.string(), "is the index of another map; choose another --out or remove it yourself");
  }
}

void RetrievalIndex::Save(const fs::path& out) const {
  // "idx/" would put idx/.partial inside the folder that is replaced.
  const fs::path dir = WithoutTrailingSeparators(out);
  CheckOutput(dir, map_fingerprint_);
  const fs::path partial = dir.string() + ".partial";
  std::error_code ec;
  fs::remove_all(partial, ec);
  try {
    SaveInto(partial);
  } catch (...) {
    fs::remove_all(partial, ec);  // nothing half-written stays behind
    throw;
  }
  // The old index steps aside (OUT.old) until the new one is in place, so a
  // failure leaves the old one and no OUT.partial.
  const fs::path old = dir.string() + ".old";
  fs::remove_all(old, ec);
  ec.clear();
  const bool had = fs::exists(dir, ec);
  if (had) fs::rename(dir, old, ec);
  if (!ec) fs::rename(partial, dir, ec);
  if (ec) {
    const std::string reason = ec.message();
    if (had && !fs::exists(dir)) fs::rename(old, dir, ec);
    fs::remove_all(partial, ec);
    throw InputError::InFile(dir.string(), "cannot be replaced: " + reason);
  }
  fs::remove_all(old, ec);
}

void RetrievalIndex::SaveInto(const fs::path& partial) const {
  fs::create_directories(partial);
  descriptor_->Save(partial / "descriptor");
  FloatMatrix m{descriptors_.size(), static_cast<std::size_t>(descriptor_->Dimension()), {}};
  for (const std::vector<float>& d : descriptors_) m.data.insert(m.data.end(), d.begin(), d.end());
  WriteFloatMatrix(partial / "descriptors.f32", m);
  if (index_->options().type != IndexType::kFlat) index_->Save(partial / "index.faiss");
  nlohmann::json images = nlohmann::json::array();
  for (std::size_t i = 0; i < names_.size(); ++i) images.push_back({{"name", names_[i]}, {"camera", cameras_[i]}});
  const nlohmann::json manifest = {{"format", "proca-index"}, {"version", 1},
                                   {"method", method_},        {"map_fingerprint", map_fingerprint_},
                                   {"dimension", descriptor_->Dimension()}, {"bytes_per_image", BytesPerImage()},
                                   {"encode_seconds", encode_seconds_}, {"search", SearchJson(index_->options())},
                                   {"index_bytes_per_image", IndexBytesPerImage()}, {"images", images}};
  WriteFileAtomically(partial / "manifest.json", manifest.dump(1) + "\n");
}

RetrievalIndex RetrievalIndex::Load(const fs::path& dir) {
  // A field of the wrong type (a number for a name, say) throws from
  // nlohmann's accessors anywhere below: named here as bad input.
  try {
    return LoadFolder(dir);
  } catch (const nlohmann::json::exception& e) {
    throw InputError::InFile((dir / "manifest.json").string(), std::string("bad field: ") + e.what());
  }
}

RetrievalIndex RetrievalIndex::LoadFolder(const fs::path& dir) {
  const fs::path file = dir / "manifest.json";
  std::ifstream in(file);
  if (!in) throw InputError::InFile(file.string(), "cannot open (not a proca index?)");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (!j.is_object() || j.value("format", "") != "proca-index") {
    throw InputError::InFile(file.string(), "not a proca index manifest");
  }
  if (j.value("version", nlohmann::json()) != 1) {
    throw InputError::InFile(file.string(), "index format version " + j.value("version", nlohmann::json()).dump() +
                                                ", this proca reads version 1; rebuild the index");
  }
  RetrievalIndex r;
  r.method_ = j.at("method").get<std::string>();  // a field of the wrong type: Load() names it
  r.map_fingerprint_ = j.at("map_fingerprint").get<std::string>();
  r.encode_seconds_ = j.value("encode_seconds", 0.0);
  for (const nlohmann::json& im : j.at("images")) {
    r.names_.push_back(im.at("name").get<std::string>());
    r.cameras_.push_back(im.at("camera").get<std::string>());
  }
  r.descriptor_ = LoadGlobalDescriptor(dir / "descriptor");
  if (r.descriptor_->Method() != r.method_) {
    throw InputError::InFile(file.string(), "names method \"" + r.method_ + "\" but its descriptor is " +
                                                r.descriptor_->Method());
  }
  if (j.value("dimension", nlohmann::json()) != r.descriptor_->Dimension()) {
    throw InputError::InFile(file.string(), "dimension " + j.value("dimension", nlohmann::json()).dump() +
                                                " disagrees with its descriptor's " +
                                                std::to_string(r.descriptor_->Dimension()));
  }
  const FloatMatrix m = ReadFloatMatrix(dir / "descriptors.f32");
  if (m.rows != r.names_.size() || m.cols != static_cast<std::size_t>(r.descriptor_->Dimension())) {
    throw InputError::InFile((dir / "descriptors.f32").string(),
                             "holds " + std::to_string(m.rows) + "x" + std::to_string(m.cols) + " values, the manifest " +
                                 std::to_string(r.names_.size()) + "x" + std::to_string(r.descriptor_->Dimension()));
  }
  for (std::size_t i = 0; i < m.rows; ++i) {
    r.descriptors_.emplace_back(m.data.begin() + static_cast<std::ptrdiff_t>(i * m.cols),
                                m.data.begin() + static_cast<std::ptrdiff_t>((i + 1) * m.cols));
  }
  PlaceIndexOptions search;
  try {
    search = SearchFromJson(j.value("search", nlohmann::json::object()));
  } catch (const nlohmann::json::exception& e) {
    throw InputError::InFile(file.string(), std::string("bad search field: ") + e.what());
  } catch (const InputError& e) {
    throw InputError::InFile(file.string(), e.what());
  }
  if (search.type == IndexType::kFlat) {
    r.BuildSearch(search);
  } else {
    r.index_ = std::make_shared<PlaceIndex>(PlaceIndex::Load(dir / "index.faiss", search, r.names_, r.cameras_));
    if (r.index_->dimension() != r.descriptor_->Dimension()) {
      throw InputError::InFile((dir / "index.faiss").string(), "has another dimension than the descriptor");
    }
  }
  return r;
}

void RetrievalIndex::CheckBuiltFor(const ReferenceMap& map, const std::string& what) const {
  if (MapFingerprint(map) != map_fingerprint_) {
    throw InputError(what + " was built for another map (fingerprint " + map_fingerprint_ + ", this map " +
                     MapFingerprint(map) + "); rebuild it with proca index");
  }
  // The fingerprint covers the map, not an edited manifest.
  std::map<std::string, std::string> camera_of;
  for (const MapImage& im : map.images) camera_of[im.name] = map.cameras.at(im.camera).key;
  for (std::size_t i = 0; i < names_.size(); ++i) {
    const auto it = camera_of.find(names_[i]);
    if (it == camera_of.end()) throw InputError(what + " lists the image " + names_[i] + ", which is not in the map");
    if (it->second != cameras_[i]) {
      throw InputError(what + " gives the image " + names_[i] + " the camera \"" + cameras_[i] + "\", the map \"" +
                       it->second + "\"");
    }
  }
}

std::vector<RetrievalHit> RetrievalIndex::Search(const std::vector<float>& query, int k, const std::string& camera) const {
  if (static_cast<int>(query.size()) != descriptor_->Dimension()) {
    throw InputError("query descriptor has " + std::to_string(query.size()) + " values, the index " +
                     std::to_string(descriptor_->Dimension()));
  }
  return index_->Search(query.data(), k, camera);
}

}  // namespace proca
