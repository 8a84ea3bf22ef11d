#include "dataset/synth/scene_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/input_error.h"

namespace proca::synth {
namespace {

// Closest point on triangle abc to p (Ericson, Real-Time Collision
// Detection, 5.1.5), returned as its distance.
double PointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  }
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

}  // namespace

TriangleMesh ReadScenePly(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError::InFile(path.string(), "cannot open mesh");
  std::string line;
  std::size_t nv = 0, nf = 0;
  bool binary = false;
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream f(line);
    std::string w1, w2;
    f >> w1 >> w2;
    if (w1 == "format") binary = w2 == "binary_little_endian";
    if (w1 == "element" && w2 == "vertex") f >> nv;
    if (w1 == "element" && w2 == "face") f >> nf;
  }
  if (!binary || line != "end_header") {
    throw InputError::InFile(path.string(), "not a binary little-endian PLY written by proca synth");
  }
  TriangleMesh mesh;
  mesh.vertices.resize(nv);
  in.read(reinterpret_cast<char*>(mesh.vertices.data()), static_cast<std::streamsize>(nv * 3 * sizeof(float)));
  mesh.faces.resize(nf);
  for (std::size_t i = 0; i < nf && in; ++i) {
    unsigned char count = 0, rgb[3];
    in.read(reinterpret_cast<char*>(&count), 1);
    if (count != 3) throw InputError::InFile(path.string(), "only triangle faces are supported");
    in.read(reinterpret_cast<char*>(mesh.faces[i].data()), 12);
    in.read(reinterpret_cast<char*>(rgb), 3);
  }
  if (!in) throw InputError::InFile(path.string(), "mesh is truncated");
  for (const auto& f : mesh.faces) {
    for (std::int32_t v : f) {
      if (v < 0 || static_cast<std::size_t>(v) >= nv) throw InputError::InFile(path.string(), "bad vertex index");
    }
  }
  return mesh;
}

MeshDistance::MeshDistance(const TriangleMesh& mesh, float cell_m) : mesh_(mesh), cell_(cell_m) {
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
    float x0 = 1e30f, x1 = -1e30f, y0 = 1e30f, y1 = -1e30f;
    for (std::int32_t v : mesh.faces[i]) {
      x0 = std::min(x0, mesh.vertices[v].x());
      x1 = std::max(x1, mesh.vertices[v].x());
      y0 = std::min(y0, mesh.vertices[v].y());
      y1 = std::max(y1, mesh.vertices[v].y());
    }
    for (int x = static_cast<int>(std::floor(x0 / cell_)); x <= static_cast<int>(std::floor(x1 / cell_)); ++x) {
      for (int y = static_cast<int>(std::floor(y0 / cell_)); y <= static_cast<int>(std::floor(y1 / cell_)); ++y) {
        cells_[Key(x, y)].push_back(static_cast<std::int32_t>(i));
      }
    }
  }
}

double MeshDistance::Distance(const Eigen::Vector3d& p, double max_m) const {
  double best = max_m;
  const int x0 = static_cast<int>(std::floor((p.x() - max_m) / cell_)), x1 = static_cast<int>(std::floor((p.x() + max_m) / cell_));
  const int y0 = static_cast<int>(std::floor((p.y() - max_m) / cell_)), y1 = static_cast<int>(std::floor((p.y() + max_m) / cell_));
  for (int x = x0; x <= x1; ++x) {
    for (int y = y0; y <= y1; ++y) {
      const auto it = cells_.find(Key(x, y));
      if (it == cells_.end()) continue;
      for (std::int32_t f : it->second) {
        const auto& t = mesh_.faces[f];
        best = std::min(best, PointTriangleDistance(p, mesh_.vertices[t[0]].cast<double>(),
                                                    mesh_.vertices[t[1]].cast<double>(),
                                                    mesh_.vertices[t[2]].cast<double>()));
      }
    }
  }
  return best;
}

std::vector<double> MeshDistance::SortedDistances(const std::vector<Eigen::Vector3d>& points, double max_m) const {
  std::vector<double> d;
  d.reserve(points.size());
  for (const Eigen::Vector3d& p : points) d.push_back(Distance(p, max_m));
  std::sort(d.begin(), d.end());
  return d;
}

}  // namespace proca::synth
