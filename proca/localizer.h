// Coarse to fine for one query, one rig frame or a traversal: candidates
// (a retrieval index, the oracle or every image; narrowed to a position
// prior's circle when there is one), the fine stage (SIFT matched to the
// candidates' 3D points, RANSAC PnP, refinement) or the top-1 pose, the
// checks against the prior, and with a rig the frame's cameras localized
// together. Results are plain data; `proca localize` writes each as one
// line of its log.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dataset/color_image.h"
#include "geometry/camera.h"
#include "geometry/pose.h"
#include "localization/pose_covariance.h"
#include "localization/sequence_prior.h"
#include "mapping/map_store.h"
#include "proca/localizer_config.h"
#include "proca/retriever.h"
#include "retrieval/global_descriptor.h"

namespace proca {

struct Query {
  Query(std::string name_, std::filesystem::path image_, Camera camera_, std::string camera_key_ = {})
      : name(std::move(name_)), image(std::move(image_)), camera(std::move(camera_)),
        camera_key(std::move(camera_key_)) {}

  std::string name;
  std::filesystem::path image;  // read from disk, unless `pixels` is given
  // The image in memory (a camera's frame): used instead of the file, whose
  // path may then be empty. Shared, so that copies of the query are cheap.
  // SIFT sees GrayPixels of it; a JPEG file is read as its Y channel, so the
  // two can differ by a grey level (proca's retrieval sees the same RGB).
  std::shared_ptr<const ColorImage> pixels;
  // The intrinsics; given for another resolution of the image's aspect
  // ratio, they are rescaled to the image as it is on disk.
  Camera camera;
  std::string camera_key;      // the rig's camera ("c0"), for same_camera, the rig and the sequence
  double time_s = 0;           // the sequence and the rig order and group by it
  std::optional<Pose> truth;   // world to camera; the oracle's candidates come from it
  // A position prior (e.g. GPS): the candidates are taken inside its
  // circle, and a pose must agree with it. It replaces the sequence's.
  std::optional<PositionPrior> prior;
  // CandidateRetrieval::kPairs: the map images to try, by name, best first
  // (the first top_k of them; with a prior, the first top_k inside it).
  std::vector<std::string> candidates;
  std::string condition;  // the benchmark's condition (Table I's column), or empty
};

enum class QueryStatus {
  kRefined,    // a pose from the 2D-3D correspondences
  kCopied,     // copy mode: the first candidate's pose
  kFallback,   // no pose stood: the first candidate's pose
  kFailed,     // no pose at all
  kPredicted,  // sequence: nothing localized; where the motion puts the camera
  kRig,        // the frame's rig pose, through this camera's place on the rig
};
// "refined", "copied", "fallback", "failed", "predicted", "rig".
std::string_view NameOf(QueryStatus status);
// The status of that name (a log line's); nullopt for another name.
std::optional<QueryStatus> QueryStatusNamed(const std::string& name);

// Where the candidates that were used came from, with a prior.
enum class CandidatesFrom {
  kGlobal,            // the retrieval's top-k (nothing mapped inside the prior)
  kPrior,             // the top-k inside the prior's circle
  kGlobalAfterPrior,  // the prior's failed; the query's own top-k did not
  kMotion,            // neither localized: the motion's pose
};
// "global", "prior", "global after the prior", "motion".
std::string_view NameOf(CandidatesFrom from);

struct Candidate {
  std::uint32_t image = 0;  // index into the map's images
  std::optional<float> score;      // the retrieval index's
  std::optional<ViewShift> shift;  // what the re-ranking measured of it (none: not aligned)
};

// The fine stage's counts, for a query it ran on.
struct FineStageCounts {
  std::size_t features = 0;
  int correspondences = 0, inliers = 0;
  double inlier_ratio = 0, mean_inlier_error_px = 0;
  std::vector<std::uint32_t> contributing;  // candidates with an inlier (map image indices)
};

// A rig frame's joint pose, as one member camera saw it.
struct RigOutcome {
  std::size_t correspondences = 0;  // over the frame's cameras
  bool success = false;
  std::size_t inliers = 0;
  std::map<std::string, int> inliers_per_camera;  // by query name
  std::string message;   // why there is no rig pose
  std::string rejected;  // why this camera did not take it ("off the map", "off the prior")
};

// Seconds per stage; a stage that did not run has none.
struct StageSeconds {
  std::optional<double> retrieval, features, matching, ransac, refine, rig;
  double total = 0;
};

struct QueryResult {
  std::string name;
  QueryStatus status = QueryStatus::kFailed;
  std::optional<Pose> pose;                  // world to camera
  std::optional<PoseCovariance> covariance;  // of a refined pose: [theta, c] (pose_covariance.h)
  std::optional<FineStageCounts> fine;
  std::vector<Candidate> candidates;  // those used, best first
  bool reranked = false;              // candidates carry the re-ranking's shifts
  std::optional<PositionPrior> prior;
  std::optional<CandidatesFrom> candidates_from;  // with a prior (given or the sequence's)
  std::optional<RigOutcome> rig;
  std::string message;   // why there is no refined pose (or why the query could not be encoded)
  std::string rejected;  // a refined pose that was not kept, and why
  StageSeconds seconds;
};

// A frame member that an earlier run localized (a resumed run): it is not
// localized again, but its pose still feeds the sequence prior.
struct KnownResult {
  QueryStatus status = QueryStatus::kFailed;
  std::optional<Pose> pose;
};

// The camera for the image as it is on disk (Query::camera). Throws
// InputError for an unreadable or truncated image, or one of another
// aspect ratio.
Camera CameraForImage(const std::filesystem::path& image, const Camera& camera);
// The camera for the query's image (its pixels when given, else its file).
Camera CameraForQuery(const Query& query);

class Localizer {
 public:
  // `retriever` (kept by pointer; it and `map` must outlive the localizer)
  // is needed by CandidateRetrieval::kIndex only. Throws InputError for a
  // config that means nothing or an index built for another map.
  Localizer(const ReferenceMap& map, const Retriever* retriever, LocalizerConfig config);
  ~Localizer();
  Localizer(Localizer&&) noexcept;

  // One query alone. Never throws for a query that cannot be localized
  // (its status says so, its message why); throws InputError for a query
  // the config cannot serve (the oracle without truth).
  QueryResult Localize(const Query& query) const;

  // One rig frame: `cameras` (sharing a time) each localized alone and,
  // where one fails and the config has a rig, together with the frame's
  // cameras through the rig (GP3P). `helpers` are more cameras of the
  // frame, localized only to lend their matches; `known[i]`, when given
  // and set, means cameras[i] was localized earlier (see KnownResult).
  // Returns one result per camera not known, in order.
  std::vector<QueryResult> LocalizeFrame(const std::vector<Query>& cameras, const std::vector<Query>& helpers = {},
                                         const std::vector<std::optional<KnownResult>>& known = {}) const;

  // The candidates Localize tries first for the query (inside its prior's
  // circle if it has one): the ranking, narrowed and re-ranked, without the
  // fine stage. `code`, when given, gets the query's global code
  // (CandidateRetrieval::kIndex). Throws InputError for an image the
  // retriever cannot encode.
  std::vector<Candidate> Retrieve(const Query& query, std::vector<float>* code = nullptr) const;

  // The query's global code (the retriever's method).
  std::vector<float> Encode(const std::filesystem::path& image) const;
  std::vector<float> Encode(const ColorImage& image) const;

  const LocalizerConfig& config() const { return config_; }
  const ReferenceMap& map() const { return map_; }

 private:
  friend class SequenceLocalizer;
  struct Impl;
  // LocalizeFrame, with the sequence's prior when given.
  std::vector<QueryResult> Frame(const std::vector<Query>& cameras, const std::vector<Query>& helpers,
                                 const std::vector<std::optional<KnownResult>>& known, SequencePrior* sequence) const;

  const ReferenceMap& map_;
  const Retriever* retriever_;
  LocalizerConfig config_;
  std::unique_ptr<Impl> impl_;
};

// A traversal localized online: each query's candidates narrowed to where
// the earlier ones put the vehicle (constant velocity, SequencePrior), a
// weaker pose accepted when it agrees with the motion, and a frame that
// localizes neither way placed where the motion says. Queries go in time
// order (a frame's cameras together).
class SequenceLocalizer {
 public:
  SequenceLocalizer(const ReferenceMap& map, const Retriever* retriever, LocalizerConfig config);

  QueryResult Localize(const Query& query);
  std::vector<QueryResult> LocalizeFrame(const std::vector<Query>& cameras, const std::vector<Query>& helpers = {},
                                         const std::vector<std::optional<KnownResult>>& known = {});
  // A pose from elsewhere (an earlier run) as a fix of the prior.
  void AddFix(const Query& query, const Pose& pose);

  const Localizer& localizer() const { return localizer_; }

 private:
  Localizer localizer_;
  SequencePrior sequence_;
};

}  // namespace proca
