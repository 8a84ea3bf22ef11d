#include "proca/query_set.h"

#include <map>

#include "core/input_error.h"
#include "dataset/camera_list_io.h"
#include "dataset/cmu_conditions.h"
#include "dataset/cmu_dataset.h"
#include "dataset/pose_list_io.h"

namespace proca {

std::vector<Query> QueriesFromCmuSlice(const std::filesystem::path& dataset, int slice_number) {
  const CmuDataset ds = CmuDataset::Open(dataset);
  const CmuSlice& slice = ds.Slice(slice_number);
  std::map<std::string, Pose> truth;
  for (const NamedPose& p : ds.QueryPoses(slice_number)) truth.emplace(p.name, p.pose);
  std::vector<Query> out;
  for (const std::string& name : ds.TestImages(slice_number)) {
    Query q{name, slice.QueryDir() / name, ds.CameraOfImage(name), CameraIdOfImage(name)};
    try {
      q.time_s = 1e-6 * static_cast<double>(ParseCmuImageName(name).timestamp_us);
    } catch (const InputError&) {
      // A name without a time: the sequence and the rig refuse it, nothing else needs one.
    }
    const auto it = truth.find(name);
    if (it != truth.end()) q.truth = it->second;
    if (const std::optional<Condition> c = ConditionOfImage(name)) q.condition = c->WeatherColumn();
    out.push_back(std::move(q));
  }
  if (out.empty()) throw InputError::InFile(slice.TestListFile().string(), "lists no query images");
  return out;
}

std::vector<Query> QueriesFromList(const std::filesystem::path& list, const std::filesystem::path& images,
                                       const std::filesystem::path& truth_file) {
  std::map<std::string, Pose> truth;
  if (!truth_file.empty()) {
    for (const NamedPose& p : ReadSubmission(truth_file)) truth.emplace(p.name, p.pose);
  }
  std::vector<Query> out;
  for (const NamedCamera& c : ReadQueryList(list)) {
    Query q{c.name, images / c.name, c.camera, c.name};
    const auto it = truth.find(c.name);
    if (it != truth.end()) q.truth = it->second;
    if (const std::optional<Condition> cond = ConditionOfImage(c.name)) q.condition = cond->WeatherColumn();
    out.push_back(std::move(q));
  }
  if (out.empty()) throw InputError::InFile(list.string(), "lists no query images");
  return out;
}

}  // namespace proca
