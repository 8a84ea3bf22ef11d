// `import proca`: the library's localizer from Python (pybind11). The types
// are the C++ API's (proca/proca.h); what is Python's own: images are numpy
// H x W x 3 uint8 (RGB), poses follow pycolmap's older Image fields (qvec
// w x y z and tvec, world to camera) with a 4 x 4 matrix, a covariance is a
// 6 x 6 numpy array, and proca::InputError is proca.InputError (a
// ValueError). Localization runs with the GIL released, so threads that
// share a Localizer localize at once.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dataset/color_image.h"
#include "dataset/pose_list_io.h"
#include "proca/proca.h"

namespace py = pybind11;
namespace fs = std::filesystem;

namespace proca {
namespace {

using Matrix4 = Eigen::Matrix4d;

// A numpy H x W x 3 uint8 array as an image. Anything else is refused
// rather than cast: a float image in [0, 1] cast to uint8 would be black.
std::shared_ptr<const ColorImage> PixelsOf(const py::array& array, const std::string& what) {
  if (!array.dtype().is(py::dtype::of<std::uint8_t>())) {
    throw InputError(what + ": an image must be a numpy uint8 array (H x W x 3, RGB), not dtype " +
                     std::string(py::str(array.dtype())));
  }
  if (array.ndim() != 3 || array.shape(2) != 3) {
    std::string shape;
    for (py::ssize_t d = 0; d < array.ndim(); ++d) shape += (d ? " x " : "") + std::to_string(array.shape(d));
    throw InputError(what + ": an image must be H x W x 3 (RGB), not " + (shape.empty() ? "a scalar" : shape));
  }
  const auto c = py::array_t<std::uint8_t, py::array::c_style>::ensure(array);  // a copy only if strided
  auto image = std::make_shared<ColorImage>();
  image->height = static_cast<int>(c.shape(0));
  image->width = static_cast<int>(c.shape(1));
  image->rgb.assign(c.data(), c.data() + c.size());
  CheckColorImage(*image, what);
  return image;
}

py::array_t<std::uint8_t> ArrayOf(const ColorImage& image) {
  py::array_t<std::uint8_t> out({image.height, image.width, 3});
  std::memcpy(out.mutable_data(), image.rgb.data(), image.rgb.size());
  return out;
}

bool IsArray(const py::handle& h) { return py::isinstance<py::array>(h); }

fs::path PathOf(const py::handle& h) { return fs::path(py::str(py::module_::import("os").attr("fspath")(h))); }

// A query's image: a path (str or os.PathLike) or pixels.
void SetImage(Query* q, const py::object& image) {
  if (IsArray(image)) {
    q->pixels = PixelsOf(image.cast<py::array>(), "query " + q->name);
    q->image.clear();
  } else {
    q->image = PathOf(image);
    q->pixels.reset();
  }
}

Query MakeQuery(const std::string& name, const py::object& image, const Camera& camera, const std::string& camera_key,
                double time_s, const std::optional<Pose>& truth, const std::vector<std::string>& candidates) {
  Query q(name, {}, camera, camera_key);
  SetImage(&q, image);
  q.time_s = time_s;
  q.truth = truth;
  q.candidates = candidates;
  return q;
}

// A result with the candidates' names (a QueryResult holds map indices).
struct PyCandidate {
  std::string name;
  std::uint32_t image = 0;
  std::optional<float> score;
  std::optional<double> shift, correlation;
};

struct PyResult {
  QueryResult r;
  std::vector<PyCandidate> candidates;
};

PyResult WithNames(QueryResult r, const ReferenceMap& map) {
  PyResult out;
  for (const Candidate& c : r.candidates) {
    PyCandidate p{map.images.at(c.image).name, c.image, c.score, std::nullopt, std::nullopt};
    if (c.shift) {
      p.shift = c.shift->shift;
      p.correlation = c.shift->correlation;
    }
    out.candidates.push_back(std::move(p));
  }
  out.r = std::move(r);
  return out;
}

std::vector<PyResult> WithNames(std::vector<QueryResult> results, const ReferenceMap& map) {
  std::vector<PyResult> out;
  for (QueryResult& r : results) out.push_back(WithNames(std::move(r), map));
  return out;
}

Pose PoseFromMatrix(const Eigen::MatrixXd& m) {
  if (!((m.rows() == 3 || m.rows() == 4) && m.cols() == 4)) {
    throw InputError("a pose matrix must be 3 x 4 or 4 x 4, not " + std::to_string(m.rows()) + " x " +
                     std::to_string(m.cols()));
  }
  if (!m.allFinite()) throw InputError("a pose matrix must be finite");
  const Eigen::Matrix3d r = m.block<3, 3>(0, 0);
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0) {
    throw InputError("a pose matrix's 3 x 3 block must be a rotation");
  }
  return Pose(r, Eigen::Vector3d(m.block<3, 1>(0, 3)));
}

Pose PoseFromQt(const Eigen::Vector4d& qvec, const Eigen::Vector3d& tvec) {
  if (!qvec.allFinite() || !tvec.allFinite()) throw InputError("a pose must be finite");
  if (qvec.norm() < 1e-12) throw InputError("a pose's quaternion must not be zero");
  return Pose(Eigen::Quaterniond(qvec[0], qvec[1], qvec[2], qvec[3]), tvec);
}

Matrix4 Matrix4Of(const Pose& p) {
  Matrix4 m = Matrix4::Identity();
  m.block<3, 4>(0, 0) = p.Matrix();
  return m;
}

}  // namespace
}  // namespace proca

PYBIND11_MODULE(proca, m) {
  using namespace proca;
  m.doc() = "proca: coarse-to-fine visual localization (PROCA retrieval, SIFT 2D-3D matching, RANSAC PnP, refinement)";
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);

  py::class_<Pose>(m, "Pose", "World-to-camera pose: x_cam = R x_world + t (COLMAP's and the benchmark's)")
      .def(py::init<>())
      .def(py::init(&PoseFromQt), py::arg("qvec"), py::arg("tvec"),
           "From a unit quaternion (w, x, y, z; normalised) and a translation")
      .def(py::init(&PoseFromMatrix), py::arg("matrix"), "From a 3 x 4 or 4 x 4 [R | t]")
      .def_property_readonly("qvec",
                             [](const Pose& p) {
                               const Eigen::Quaterniond& q = p.Quaternion();
                               return Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
                             })
      .def_property_readonly("tvec", [](const Pose& p) { return Eigen::Vector3d(p.Translation()); })
      .def("rotation_matrix", &Pose::Rotation)
      .def("matrix", &Matrix4Of, "4 x 4 [R t; 0 0 0 1]")
      .def("projection_center", &Pose::Center, "The camera centre in world coordinates (-R^T t)")
      .def("inverse", &Pose::Inverse)
      .def("__mul__", &Pose::operator*)
      .def("__repr__", [](const Pose& p) {
        const Eigen::Quaterniond& q = p.Quaternion();
        const Eigen::Vector3d& t = p.Translation();
        return "Pose(qvec=[" + std::to_string(q.w()) + ", " + std::to_string(q.x()) + ", " + std::to_string(q.y()) +
               ", " + std::to_string(q.z()) + "], tvec=[" + std::to_string(t.x()) + ", " + std::to_string(t.y()) +
               ", " + std::to_string(t.z()) + "])";
      });

  py::class_<Camera>(m, "Camera", "COLMAP's camera models and parameter order")
      .def(py::init([](const std::string& model, int width, int height, std::vector<double> params) {
             return Camera(CameraModelFromName(model), width, height, std::move(params));
           }),
           py::arg("model"), py::arg("width"), py::arg("height"), py::arg("params"))
      .def_property_readonly("model", [](const Camera& c) { return std::string(CameraModelName(c.model())); })
      .def_property_readonly("width", &Camera::width)
      .def_property_readonly("height", &Camera::height)
      .def_property_readonly("params", &Camera::params)
      .def("__eq__", &Camera::operator==)
      .def("__repr__", [](const Camera& c) {
        return "Camera(" + std::string(CameraModelName(c.model())) + ", " + std::to_string(c.width()) + "x" +
               std::to_string(c.height()) + ")";
      });

  py::class_<ReferenceMap>(m, "ReferenceMap", "A map proca map wrote: images with poses and features, 3D points")
      .def_static("load", &ReferenceMap::Load, py::arg("path"), "A map folder or its map.proca",
                  py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("num_images", [](const ReferenceMap& map) { return map.images.size(); })
      .def_property_readonly("num_points", [](const ReferenceMap& map) { return map.points.size(); })
      .def_property_readonly("image_names",
                             [](const ReferenceMap& map) {
                               std::vector<std::string> names;
                               for (const MapImage& im : map.images) names.push_back(im.name);
                               return names;
                             })
      .def("image_pose", [](const ReferenceMap& map, std::uint32_t image) { return map.images.at(image).pose; },
           py::arg("image"), "The pose of map image `image` (its place in image_names)");

  py::class_<Retriever>(m, "Retriever", "A retrieval index (proca index): PROCA, DenseVLAD or the thumbnail")
      .def_static("load", &Retriever::Load, py::arg("index"), py::arg("reference_images") = fs::path(),
                  "`reference_images`: the map's image folder, for re-ranking an index without its maps",
                  py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("method", &Retriever::Method)
      .def_property_readonly("dimension", &Retriever::Dimension)
      .def_property_readonly("can_rerank", &Retriever::CanRerank)
      .def(
          "encode",
          [](const Retriever& r, const py::object& image) {
            std::vector<float> code;
            if (IsArray(image)) {
              const std::shared_ptr<const ColorImage> pixels = PixelsOf(image.cast<py::array>(), "image");
              py::gil_scoped_release release;
              code = r.Encode(*pixels);
            } else {
              const fs::path path = PathOf(image);
              py::gil_scoped_release release;
              code = r.Encode(path);
            }
            return py::array_t<float>(static_cast<py::ssize_t>(code.size()), code.data());
          },
          py::arg("image"), "The global code (unit length, float32) of an image path or numpy RGB array")
      .def(
          "search",
          [](const Retriever& r, const std::vector<float>& code, int k, const std::string& camera) {
            std::vector<std::pair<std::string, float>> out;
            for (const RetrievedImage& h : r.Search(code, k, camera)) out.emplace_back(h.name, h.score);
            return out;
          },
          py::arg("code"), py::arg("k"), py::arg("camera") = "", "The k most similar references: (name, cosine)");

  py::enum_<CandidateRetrieval>(m, "CandidateRetrieval")
      .value("index", CandidateRetrieval::kIndex)
      .value("oracle", CandidateRetrieval::kOracle)
      .value("exhaustive", CandidateRetrieval::kExhaustive)
      .value("pairs", CandidateRetrieval::kPairs);
  py::enum_<PoseMode>(m, "PoseMode").value("refine", PoseMode::kRefine).value("copy", PoseMode::kCopy);

  // The fields a caller sets most; the defaults are proca localize's.
  py::class_<LocalizerConfig>(m, "LocalizerConfig", "The localizer's settings; the defaults are proca localize's")
      .def(py::init<>())
      .def_readwrite("retrieval", &LocalizerConfig::retrieval)
      .def_readwrite("mode", &LocalizerConfig::mode)
      .def_readwrite("top_k", &LocalizerConfig::top_k)
      .def_readwrite("same_camera", &LocalizerConfig::same_camera)
      .def_property(
          "rerank_k", [](const LocalizerConfig& c) { return c.rerank.k; },
          [](LocalizerConfig& c, int k) { c.rerank.k = k; })
      .def_property(
          "rerank_radius_m", [](const LocalizerConfig& c) { return c.rerank.radius_m; },
          [](LocalizerConfig& c, double r) { c.rerank.radius_m = r; })
      .def_readwrite("oracle_max_angle_deg", &LocalizerConfig::oracle_max_angle_deg)
      .def_property(
          "max_features", [](const LocalizerConfig& c) { return c.sift.max_features; },
          [](LocalizerConfig& c, int n) { c.sift.max_features = n; })
      .def_property(
          "ratio", [](const LocalizerConfig& c) { return c.fine.matching.ratio; },
          [](LocalizerConfig& c, double r) { c.fine.matching.ratio = r; })
      .def_property(
          "ransac_max_error_px", [](const LocalizerConfig& c) { return c.fine.pose.max_error_px; },
          [](LocalizerConfig& c, double e) { c.fine.pose.max_error_px = e; })
      .def_property(
          "ransac_tight_error_px", [](const LocalizerConfig& c) { return c.fine.pose.tight_error_px; },
          [](LocalizerConfig& c, double e) { c.fine.pose.tight_error_px = e; })
      .def_property(
          "min_inliers", [](const LocalizerConfig& c) { return c.fine.pose.min_inliers; },
          [](LocalizerConfig& c, int n) { c.fine.pose.min_inliers = n; })
      .def_property(
          "threads", [](const LocalizerConfig& c) { return c.fine.threads; },
          [](LocalizerConfig& c, int n) { c.fine.threads = n; });

  py::class_<Query>(m, "Query", "An image to localize: a path or a numpy H x W x 3 uint8 RGB array, and its camera")
      .def(py::init(&MakeQuery), py::arg("name"), py::arg("image"), py::arg("camera"), py::arg("camera_key") = "",
           py::arg("time_s") = 0.0, py::arg("truth") = std::nullopt,
           py::arg("candidates") = std::vector<std::string>())
      .def_readwrite("name", &Query::name)
      .def_property(
          "image",
          [](const Query& q) -> py::object {
            if (q.pixels) return ArrayOf(*q.pixels);
            return py::cast(q.image);
          },
          [](Query& q, const py::object& image) { SetImage(&q, image); })
      .def_property_readonly("has_pixels", [](const Query& q) { return q.pixels != nullptr; })
      .def_readwrite("camera", &Query::camera)
      .def_readwrite("camera_key", &Query::camera_key)
      .def_readwrite("time_s", &Query::time_s)
      .def_readwrite("truth", &Query::truth)
      .def_readwrite("candidates", &Query::candidates)
      .def_readwrite("condition", &Query::condition)
      .def("__repr__", [](const Query& q) { return "Query(" + q.name + ")"; });

  py::class_<PyCandidate>(m, "Candidate")
      .def_readonly("name", &PyCandidate::name)
      .def_readonly("image", &PyCandidate::image)
      .def_readonly("score", &PyCandidate::score)
      .def_readonly("shift", &PyCandidate::shift)
      .def_readonly("correlation", &PyCandidate::correlation)
      .def("__repr__", [](const PyCandidate& c) { return "Candidate(" + c.name + ")"; });

  py::class_<PyResult>(m, "QueryResult")
      .def_property_readonly("name", [](const PyResult& p) { return p.r.name; })
      .def_property_readonly("status", [](const PyResult& p) { return std::string(NameOf(p.r.status)); },
                             "refined, copied, fallback, failed, predicted or rig")
      .def_property_readonly("success", [](const PyResult& p) { return p.r.status == QueryStatus::kRefined; })
      .def_property_readonly("pose", [](const PyResult& p) { return p.r.pose; })
      .def_property_readonly(
          "covariance",
          [](const PyResult& p) -> std::optional<Eigen::Matrix<double, 6, 6>> {
            if (!p.r.covariance) return std::nullopt;
            return p.r.covariance->matrix;
          },
          "6 x 6 over [rotation (rad), centre (m)] of a refined pose")
      .def_property_readonly("num_inliers",
                             [](const PyResult& p) { return p.r.fine ? std::optional<int>(p.r.fine->inliers) : std::nullopt; })
      .def_property_readonly(
          "num_correspondences",
          [](const PyResult& p) { return p.r.fine ? std::optional<int>(p.r.fine->correspondences) : std::nullopt; })
      .def_property_readonly("num_features",
                             [](const PyResult& p) {
                               return p.r.fine ? std::optional<std::size_t>(p.r.fine->features) : std::nullopt;
                             })
      .def_readonly("candidates", &PyResult::candidates)
      .def_property_readonly("message", [](const PyResult& p) { return p.r.message; })
      .def_property_readonly("rejected", [](const PyResult& p) { return p.r.rejected; })
      .def_property_readonly("seconds", [](const PyResult& p) {
        py::dict d;
        const StageSeconds& s = p.r.seconds;
        for (const auto& [key, v] : {std::pair{"retrieval", s.retrieval}, std::pair{"features", s.features},
                                     std::pair{"matching", s.matching}, std::pair{"ransac", s.ransac},
                                     std::pair{"refine", s.refine}, std::pair{"rig", s.rig}}) {
          if (v) d[key] = *v;
        }
        d["total"] = s.total;
        return d;
      })
      .def("__repr__", [](const PyResult& p) { return "QueryResult(" + p.r.name + ", " + std::string(NameOf(p.r.status)) + ")"; });

  py::class_<Localizer>(m, "Localizer", "Coarse to fine: candidates, SIFT matched to their 3D points, RANSAC PnP, refinement")
      .def(py::init<const ReferenceMap&, const Retriever*, LocalizerConfig>(), py::arg("map"),
           py::arg("retriever") = nullptr, py::arg("config") = LocalizerConfig(), py::keep_alive<1, 2>(),
           py::keep_alive<1, 3>())
      .def(
          "localize",
          [](const Localizer& l, const Query& q) {
            QueryResult r;
            {
              py::gil_scoped_release release;
              r = l.Localize(q);
            }
            return WithNames(std::move(r), l.map());
          },
          py::arg("query"))
      .def(
          "localize_frame",
          [](const Localizer& l, const std::vector<Query>& cameras) {
            std::vector<QueryResult> r;
            {
              py::gil_scoped_release release;
              r = l.LocalizeFrame(cameras);
            }
            return WithNames(std::move(r), l.map());
          },
          py::arg("cameras"), "A rig frame's cameras (the config's rig localizes them together where one fails)")
      .def(
          "retrieve",
          [](const Localizer& l, const Query& q) {
            QueryResult r;
            {
              py::gil_scoped_release release;
              r.candidates = l.Retrieve(q);
            }
            return WithNames(std::move(r), l.map()).candidates;
          },
          py::arg("query"), "The candidates localize would try first, without the fine stage")
      .def_property_readonly("config", &Localizer::config);

  py::class_<SequenceLocalizer>(m, "SequenceLocalizer",
                                "A traversal localized online: each query's candidates near where the motion puts it")
      .def(py::init<const ReferenceMap&, const Retriever*, LocalizerConfig>(), py::arg("map"),
           py::arg("retriever") = nullptr, py::arg("config") = LocalizerConfig(), py::keep_alive<1, 2>(),
           py::keep_alive<1, 3>())
      .def(
          "localize",
          [](SequenceLocalizer& l, const Query& q) {
            QueryResult r;
            {
              py::gil_scoped_release release;
              r = l.Localize(q);
            }
            return WithNames(std::move(r), l.localizer().map());
          },
          py::arg("query"), "Queries go in time order")
      .def("add_fix", &SequenceLocalizer::AddFix, py::arg("query"), py::arg("pose"));

  m.def(
      "read_image",
      [](const fs::path& path) {
        ColorImage image;
        {
          py::gil_scoped_release release;
          image = ReadColorImage(path);
        }
        return ArrayOf(image);
      },
      py::arg("path"), "An image file as numpy H x W x 3 uint8 RGB (OpenCV's decoder, as proca reads files)");
  m.def("queries_from_cmu_slice", &QueriesFromCmuSlice, py::arg("dataset"), py::arg("slice"),
        "A CMU-Seasons slice's test images as queries, with their cameras and the truth where the slice has it");
  m.def("queries_from_list", &QueriesFromList, py::arg("list"), py::arg("images"), py::arg("truth") = fs::path(),
        "An hloc-style query list (name MODEL W H params per line)");
  m.def(
      "write_submission",
      [](const fs::path& path, const std::vector<std::pair<std::string, Pose>>& poses) {
        std::vector<NamedPose> named;
        for (const auto& [name, pose] : poses) named.push_back({name, pose});
        WriteSubmission(path, named);
      },
      py::arg("path"), py::arg("poses"),
      "(name, pose) pairs as the benchmark's submission (name qw qx qy qz tx ty tz), written whole or not at all");
  m.def(
      "pose_error",
      [](const Pose& estimate, const Pose& truth) {
        const PoseError e = ComputePoseError(estimate, truth);
        return std::pair{e.position_m, e.rotation_deg};
      },
      py::arg("estimate"), py::arg("truth"), "(centre distance in m, rotation angle in degrees)");
}
