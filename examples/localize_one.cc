// Localizes one query of a CMU-Seasons-layout slice (the tiny preset's, say)
// against a map and its retrieval index with proca's library, and prints
// its pose and, where the slice has the ground truth, the pose's error.
//   localize_one MAP INDEX DATASET SLICE [QUERY]   (QUERY: its place in the slice's list, default 0)
#include <iomanip>
#include <iostream>
#include <string>
#include <vector>

#include <proca/proca.h>

int main(int argc, char** argv) {
  if (argc < 5) {
    std::cerr << "usage: localize_one MAP INDEX DATASET SLICE [QUERY]\n";
    return 2;
  }
  try {
    const proca::ReferenceMap map = proca::ReferenceMap::Load(argv[1]);
    const proca::Retriever retriever = proca::Retriever::Load(argv[2]);
    const std::vector<proca::Query> queries = proca::QueriesFromCmuSlice(argv[3], std::stoi(argv[4]));
    const std::size_t n = argc > 5 ? std::stoul(argv[5]) : 0;
    if (n >= queries.size()) throw proca::InputError("the slice has " + std::to_string(queries.size()) + " queries");

    // The defaults of `proca localize --retrieval index`: the index's top 10,
    // SIFT matched to their 3D points, RANSAC PnP, refinement.
    const proca::Localizer localizer(map, &retriever, proca::LocalizerConfig{});
    const proca::Query& query = queries[n];
    const proca::QueryResult r = localizer.Localize(query);

    std::cout << query.name << ": " << proca::NameOf(r.status);
    if (r.fine) std::cout << ", " << r.fine->inliers << " inliers of " << r.fine->correspondences;
    std::cout << '\n';
    if (!r.pose) return 1;
    const Eigen::Quaterniond& q = r.pose->Quaternion();
    const Eigen::Vector3d& t = r.pose->Translation();
    std::cout << std::setprecision(17) << "world to camera: q " << q.w() << ' ' << q.x() << ' ' << q.y() << ' '
              << q.z() << " t " << t.x() << ' ' << t.y() << ' ' << t.z() << '\n';
    if (query.truth) {
      const proca::PoseError e = proca::ComputePoseError(*r.pose, *query.truth);
      std::cout << std::setprecision(3) << "error: " << e.position_m << " m, " << e.rotation_deg << " deg\n";
    }
    return 0;
  } catch (const proca::InputError& e) {
    std::cerr << "localize_one: " << e.what() << '\n';
    return 1;
  }
}
