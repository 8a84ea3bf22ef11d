#include "dataset/cmu_dataset.h"

#include <algorithm>
#include <charconv>
#include <unordered_set>

#include "core/input_error.h"
#include "core/text_io.h"
#include "dataset/camera_list_io.h"

namespace fs = std::filesystem;

namespace proca {
namespace {

bool ParseInt64(std::string_view s, std::int64_t* value) {
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *value);
  return ec == std::errc() && end == s.data() + s.size();
}

std::vector<std::string_view> SplitUnderscore(std::string_view s) {
  std::vector<std::string_view> parts;
  std::size_t begin = 0;
  while (true) {
    const std::size_t pos = s.find('_', begin);
    parts.push_back(s.substr(begin, pos - begin));
    if (pos == std::string_view::npos) break;
    begin = pos + 1;
  }
  return parts;
}

}  // namespace

std::string_view AreaName(Area area) {
  switch (area) {
    case Area::kUrban:
      return "Urban";
    case Area::kSuburban:
      return "Suburban";
    case Area::kPark:
      return "Park";
  }
  return "?";
}

Area AreaOfSlice(int slice) {
  if (slice >= 2 && slice <= 8) return Area::kUrban;
  if (slice >= 9 && slice <= 17) return Area::kSuburban;
  if (slice >= 18 && slice <= 25) return Area::kPark;
  throw InputError("slice " + std::to_string(slice) +
                   " is outside CMU-Seasons' range (urban 2-8, suburban 9-17, park 18-25)");
}

CmuImageName ParseCmuImageName(std::string_view name) {
  const std::size_t slash = name.find_last_of('/');
  const std::string_view base = slash == std::string_view::npos ? name : name.substr(slash + 1);
  const auto fail = [&]() -> InputError {
    return InputError("image name '" + std::string(name) +
                      "' is not of the form img_<index>_c<k>_<timestamp>us[_rect].<ext>");
  };
  const std::vector<std::string_view> parts = SplitUnderscore(base);
  // The original, rectified CMU-Seasons names its images ..._<timestamp>us_rect.<ext>.
  const bool rect = parts.size() == 5 && parts[4].substr(0, 5) == "rect.";
  if ((parts.size() != 4 && !rect) || parts[0] != "img") throw fail();
  CmuImageName out;
  if (!ParseInt64(parts[1], &out.index) || out.index < 0) throw fail();
  if (parts[2].size() < 2 || parts[2][0] != 'c') throw fail();
  std::int64_t cam = 0;
  if (!ParseInt64(parts[2].substr(1), &cam)) throw fail();
  out.camera_id = std::string(parts[2]);
  const std::size_t us = parts[3].find("us");
  if (us == std::string_view::npos || us == 0) throw fail();
  if (rect ? us + 2 != parts[3].size() : parts[3].find('.', us) != us + 2) throw fail();
  if (!ParseInt64(parts[3].substr(0, us), &out.timestamp_us)) throw fail();
  return out;
}

std::string CameraIdOfImage(std::string_view name) { return ParseCmuImageName(name).camera_id; }

fs::path CmuSlice::GroundTruthFile() const {
  return dir / ("ground-truth-database-images-slice" + std::to_string(number) + ".txt");
}
fs::path CmuSlice::TestListFile() const {
  return dir / ("test-images-slice" + std::to_string(number) + ".txt");
}
fs::path CmuSlice::ColmapDatabaseFile() const {
  return dir / ("database" + std::to_string(number) + ".db");
}

CmuDataset CmuDataset::Open(const fs::path& root) {
  std::error_code ec;
  if (!fs::is_directory(root, ec)) {
    throw InputError::InFile(root.string(), "dataset folder does not exist");
  }
  CmuDataset ds;
  ds.root_ = root;
  const fs::path intrinsics = root / "intrinsics.txt";
  if (!fs::is_regular_file(intrinsics, ec)) {
    throw InputError::InFile(intrinsics.string(),
                             "missing: not an Extended CMU-Seasons dataset folder");
  }
  ds.intrinsics_ = ReadIntrinsics(intrinsics);
  for (const fs::directory_entry& entry : fs::directory_iterator(root)) {
    if (!entry.is_directory()) continue;
    const std::string name = entry.path().filename().string();
    if (name.rfind("slice", 0) != 0) continue;
    std::int64_t number = 0;
    if (!ParseInt64(std::string_view(name).substr(5), &number)) continue;
    CmuSlice slice;
    slice.number = static_cast<int>(number);
    try {
      slice.area = AreaOfSlice(slice.number);
    } catch (const InputError& e) {
      throw InputError::InFile(entry.path().string(), e.what());
    }
    slice.dir = entry.path();
    ds.slices_.emplace(slice.number, slice);
  }
  if (ds.slices_.empty()) throw InputError::InFile(root.string(), "no slice<N> folders");
  return ds;
}

std::vector<int> CmuDataset::SliceNumbers() const {
  std::vector<int> out;
  for (const auto& [n, s] : slices_) out.push_back(n);
  return out;
}

const CmuSlice& CmuDataset::Slice(int number) const {
  const auto it = slices_.find(number);
  if (it != slices_.end()) return it->second;
  std::string have;
  for (const auto& [n, s] : slices_) have += (have.empty() ? "" : " ") + std::to_string(n);
  throw InputError::InFile(root_.string(),
                           "no slice" + std::to_string(number) + " (slices present: " + have + ")");
}

const Camera& CmuDataset::CameraOfImage(std::string_view name) const {
  const std::string id = CameraIdOfImage(name);
  const auto it = intrinsics_.find(id);
  if (it == intrinsics_.end()) {
    throw InputError::InFile((root_ / "intrinsics.txt").string(),
                             "no camera '" + id + "' (needed by image " + std::string(name) + ")");
  }
  return it->second;
}

std::vector<NamedPose> CmuDataset::DatabasePoses(int slice) const {
  return ReadCmuPoses(Slice(slice).GroundTruthFile());
}

std::vector<std::string> CmuDataset::TestImages(int slice) const {
  TextRecordReader reader(Slice(slice).TestListFile());
  std::vector<std::string> names;
  std::unordered_set<std::string> seen;
  while (reader.Next()) {
    reader.ExpectFields(1, "one image name per line");
    std::string name(reader.Field(0));
    if (!seen.insert(name).second) reader.Fail("image '" + name + "' listed twice");
    names.push_back(std::move(name));
  }
  return names;
}

bool CmuDataset::HasQueryPoses(int slice) const {
  std::error_code ec;
  return fs::is_directory(Slice(slice).CameraPosesDir(), ec);
}

std::vector<NamedPose> CmuDataset::QueryPoses(int slice) const {
  if (!HasQueryPoses(slice)) return {};
  std::vector<fs::path> files;
  for (const fs::directory_entry& e : fs::directory_iterator(Slice(slice).CameraPosesDir())) {
    if (e.is_regular_file() && e.path().extension() == ".txt") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<NamedPose> all;
  std::unordered_set<std::string> seen;
  for (const fs::path& file : files) {
    std::vector<NamedPose> poses = ReadCmuPoses(file);
    // Its queries would drop out of the benchmark without a word.
    if (poses.empty()) throw InputError::InFile(file.string(), "holds no poses (an empty query ground-truth file)");
    for (NamedPose& p : poses) {
      if (!seen.insert(p.name).second) {
        throw InputError::InFile(file.string(),
                                 "image '" + p.name + "' already has a pose in another file");
      }
      all.push_back(std::move(p));
    }
  }
  return all;
}

}  // namespace proca
