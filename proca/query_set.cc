#include "pipeline/query_set.h"

#include <map>

#include "core/input_error.h"
#include "dataset/camera_list_io.h"
#include "dataset/cmu_conditions.h"
#include "dataset/cmu_dataset.h"
#include "dataset/pose_list_io.h"

namespace proca {

std::vector<QueryItem> QueriesFromCmuSlice(const std::filesystem::path& dataset, int slice_number) {
  const CmuDataset ds = CmuDataset::Open(dataset);
  const CmuSlice& slice = ds.Slice(slice_number);
  std::map<std::string, Pose> truth;
  for (const NamedPose& p : ds.QueryPoses(slice_number)) truth.emplace(p.name, p.pose);
  std::vector<QueryItem> out;
  for (const std::string& name : ds.TestImages(slice_number)) {
    QueryItem q{name, slice.QueryDir() / name, CameraIdOfImage(name), ds.CameraOfImage(name), std::nullopt, ""};
    const auto it = truth.find(name);
    if (it != truth.end()) q.truth = it->second;
    if (const std::optional<Condition> c = ConditionOfImage(name)) q.condition = c->WeatherColumn();
    out.push_back(std::move(q));
  }
  if (out.empty()) throw InputError::InFile(slice.TestListFile().string(), "lists no query images");
  return out;
}

std::vector<QueryItem> QueriesFromList(const std::filesystem::path& list, const std::filesystem::path& images,
                                       const std::filesystem::path& truth_file) {
  std::map<std::string, Pose> truth;
  if (!truth_file.empty()) {
    for (const NamedPose& p : ReadSubmission(truth_file)) truth.emplace(p.name, p.pose);
  }
  std::vector<QueryItem> out;
  for (const NamedCamera& c : ReadQueryList(list)) {
    QueryItem q{c.name, images / c.name, c.name, c.camera, std::nullopt, ""};
    const auto it = truth.find(c.name);
    if (it != truth.end()) q.truth = it->second;
    if (const std::optional<Condition> cond = ConditionOfImage(c.name)) q.condition = cond->WeatherColumn();
    out.push_back(std::move(q));
  }
  if (out.empty()) throw InputError::InFile(list.string(), "lists no query images");
  return out;
}

}  // namespace proca
