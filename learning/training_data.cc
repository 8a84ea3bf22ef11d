#include "learning/training_data.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/input_error.h"

namespace proca {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::size_t TrainingSet::ImageCount() const {
  std::size_t n = 0;
  for (const auto& d : images) n += d.size();
  return n;
}

namespace {

bool IsImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".ppm" || ext == ".bmp";
}

// "CMU_urban/trainAO" -> appearance "A", occluded.
void SplitFolderName(const std::string& folder, std::string* appearance, bool* occluded) {
  std::string leaf = fs::path(folder).filename().string();
  *occluded = false;
  if (leaf.rfind("train", 0) == 0 && leaf.size() > 5) {
    leaf = leaf.substr(5);
    if (leaf.size() > 1 && leaf.back() == 'O') {
      *occluded = true;
      leaf.pop_back();
    }
  }
  *appearance = leaf;
}

// Returns the sorted position of the first image kept.
int KeepRange(const TrainingSetOptions& options, std::vector<fs::path>* names) {
  const int n = static_cast<int>(names->size());
  const int first = std::clamp(options.first, 0, n);
  const int last = options.last < 0 ? n : std::clamp(options.last, first, n);
  *names = std::vector<fs::path>(names->begin() + first, names->begin() + last);
  return first;
}

void AddDomain(TrainingSet* set, const std::string& folder, const std::string& appearance, bool occluded,
               std::vector<fs::path> images, int first_position) {
  set->first_position.push_back(first_position);
  auto it = std::find(set->appearances.begin(), set->appearances.end(), appearance);
  if (it == set->appearances.end()) it = set->appearances.insert(set->appearances.end(), appearance);
  set->domains.push_back({folder, static_cast<int>(it - set->appearances.begin()), occluded});
  set->images.push_back(std::move(images));
}

void LoadLabelled(const fs::path& dir, const fs::path& labels, const TrainingSetOptions& options, TrainingSet* set) {
  std::ifstream in(labels);
  json j;
  try {
    in >> j;
  } catch (const json::exception& e) {
    throw InputError::InFile(labels.string(), std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object() || j.empty()) {
    throw InputError::InFile(labels.string(), "expected an object {\"folder\": [image names]}");
  }
  for (const auto& [folder, names] : j.items()) {
    if (!names.is_array()) throw InputError::InFile(labels.string(), "\"" + folder + "\" is not a list of names");
    std::vector<fs::path> paths;
    for (const json& n : names) {
      if (!n.is_string()) throw InputError::InFile(labels.string(), "\"" + folder + "\" lists a non-string name");
      const fs::path p = dir / folder / n.get<std::string>();
      if (!fs::is_regular_file(p)) {
        throw InputError::InFile(labels.string(), "\"" + folder + "\" names " + n.get<std::string>() +
                                                      ", which is not at " + p.string());
      }
      paths.push_back(p);
    }
    std::sort(paths.begin(), paths.end());
    const bool had_images = !paths.empty();
    const int first = KeepRange(options, &paths);
    if (paths.empty() && had_images && options.drop_emptied_domains) continue;
    if (paths.empty()) throw InputError::InFile(labels.string(), "domain \"" + folder + "\" has no images");
    std::string appearance;
    bool occluded = false;
    SplitFolderName(folder, &appearance, &occluded);
    AddDomain(set, folder, appearance, occluded, std::move(paths), first);
  }
  set->occlusion_labels = true;
  // One-hot order by appearance name, so that the same data gives the same model.
  std::vector<std::string> sorted = set->appearances;
  std::sort(sorted.begin(), sorted.end());
  for (ProcaDomain& d : set->domains) {
    d.appearance = static_cast<int>(
        std::find(sorted.begin(), sorted.end(), set->appearances[d.appearance]) - sorted.begin());
  }
  set->appearances = sorted;
}

void LoadFolders(const fs::path& dir, const TrainingSetOptions& options, TrainingSet* set) {
  std::vector<fs::path> folders;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_directory()) folders.push_back(e.path());
  }
  std::sort(folders.begin(), folders.end());
  if (folders.empty()) {
    throw InputError(dir.string() + ": no label file (*.json) and no domain folders inside");
  }
  // The folder a PROCA label file names (CMU_urban/ with trainA, trainAO,
  // ..., masks/) read as domain folders would make every occluded folder,
  // and the masks, an appearance of its own.
  const bool proca_names = std::any_of(folders.begin(), folders.end(), [](const fs::path& f) {
    const std::string n = f.filename().string();
    return n == "masks" || (n.rfind("train", 0) == 0 && n.size() > 6 && n.back() == 'O');
  });
  if (proca_names) {
    std::string label;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir.parent_path(), ec)) {
      if (e.is_regular_file() && e.path().extension() == ".json") label = e.path().string();
    }
    throw InputError(dir.string() + ": this is one folder of the PROCA layout (train<X>O / masks folders); give the "
                     "folder that holds its label file" +
                     (label.empty() ? std::string(" (none found in ") + dir.parent_path().string() + ")"
                                    : ": " + dir.parent_path().string() + " (" + label + ")"));
  }
  for (const fs::path& f : folders) {
    std::vector<fs::path> paths;
    for (const auto& e : fs::directory_iterator(f)) {
      if (e.is_regular_file() && IsImageFile(e.path())) paths.push_back(e.path());
    }
    std::sort(paths.begin(), paths.end());
    const bool had_images = !paths.empty();
    const int first = KeepRange(options, &paths);
    if (paths.empty() && had_images && options.drop_emptied_domains) continue;
    if (paths.empty()) throw InputError(f.string() + ": domain folder has no images (.jpg, .png)");
    AddDomain(set, f.filename().string(), f.filename().string(), false, std::move(paths), first);
  }
  set->occlusion_labels = false;
}

}  // namespace

TrainingSet LoadTrainingSet(const fs::path& dir, const TrainingSetOptions& options) {
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": training data folder not found");
  TrainingSet set;
  set.root = dir;
  std::vector<fs::path> labels;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".json") labels.push_back(e.path());
  }
  if (labels.size() > 1) {
    throw InputError(dir.string() + ": more than one label file (*.json); keep one");
  }
  if (labels.size() == 1) {
    LoadLabelled(dir, labels.front(), options, &set);
  } else {
    LoadFolders(dir, options, &set);
  }
  if (set.appearances.size() < 2) {
    throw InputError(dir.string() + ": PROCA needs at least two appearance domains, found " +
                     std::to_string(set.appearances.size()));
  }
  return set;
}

namespace {

RgbImage Square(const cv::Mat& rgb, int size) {
  cv::Mat resized;
  cv::resize(rgb, resized, cv::Size(size, size), 0, 0, rgb.cols > size ? cv::INTER_AREA : cv::INTER_LINEAR);
  RgbImage out;
  out.size = size;
  out.rgb.assign(resized.data, resized.data + static_cast<std::size_t>(size) * size * 3);
  return out;
}

}  // namespace

RgbImage ReadTrainingImage(const fs::path& path, int size) {
  const cv::Mat bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) throw InputError(path.string() + ": cannot read image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return Square(rgb, size);
}

RgbImage ResizeRgb(const std::uint8_t* rgb, int width, int height, int size) {
  const cv::Mat m(height, width, CV_8UC3, const_cast<std::uint8_t*>(rgb));
  return Square(m, size);
}

std::vector<std::vector<RgbImage>> ReadTrainingImages(
    const TrainingSet& set, int size, const std::function<void(std::size_t, std::size_t)>& progress) {
  std::vector<std::vector<RgbImage>> out(set.images.size());
  const std::size_t total = set.ImageCount();
  std::size_t done = 0;
  for (std::size_t d = 0; d < set.images.size(); ++d) {
    for (const fs::path& p : set.images[d]) {
      out[d].push_back(ReadTrainingImage(p, size));
      if (progress) progress(++done, total);
    }
  }
  return out;
}

PairSampler::PairSampler(const TrainingSet& set, const ProcaProfile& profile, std::uint64_t seed)
    : set_(set),
      load_size_(profile.load_size),
      crop_size_(profile.crop_size),
      flip_(profile.flip),
      domains_of_appearance_(set.appearances.size()),
      rng_(seed) {
  for (std::size_t d = 0; d < set.domains.size(); ++d) {
    domains_of_appearance_[set.domains[d].appearance].push_back(static_cast<int>(d));
  }
}

TrainingSample PairSampler::SampleFrom(int domain) {
  TrainingSample s;
  s.domain = domain;
  s.index = std::uniform_int_distribution<int>(0, static_cast<int>(set_.images[domain].size()) - 1)(rng_);
  std::uniform_int_distribution<int> offset(0, load_size_ - crop_size_);
  s.crop_x = offset(rng_);
  s.crop_y = offset(rng_);
  s.flip = flip_ && std::uniform_int_distribution<int>(0, 1)(rng_) == 1;
  return s;
}

TrainingPair PairSampler::Next() {
  const int appearances = static_cast<int>(domains_of_appearance_.size());
  const int ax = std::uniform_int_distribution<int>(0, appearances - 1)(rng_);
  int ay = std::uniform_int_distribution<int>(0, appearances - 2)(rng_);
  if (ay >= ax) ++ay;
  const auto pick = [&](int a) {
    const std::vector<int>& d = domains_of_appearance_[a];
    return d[std::uniform_int_distribution<std::size_t>(0, d.size() - 1)(rng_)];
  };
  const int dx = pick(ax), dy = pick(ay);
  TrainingPair p;
  p.x = SampleFrom(dx);
  p.y = SampleFrom(dy);
  return p;
}

std::string PairSampler::State() const {
  std::ostringstream s;
  s << rng_;
  return s.str();
}

void PairSampler::SetState(const std::string& state) {
  std::istringstream s(state);
  s >> rng_;
  if (!s) throw InputError("corrupt sampler state in checkpoint");
}

}  // namespace proca
