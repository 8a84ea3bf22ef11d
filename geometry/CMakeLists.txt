# proca_geometry: cameras and their projection, poses, the benchmark's pose
# error, the local ENU frame. Eigen is public (in the headers);
# GeographicLib is private. reprojection_cost.h is a Ceres cost template
# for the targets that link Ceres (mapping, localization).
add_library(proca_geometry
  camera.cc
  geodetic.cc
  pose.cc
  pose_error.cc
)
target_link_libraries(proca_geometry
  PUBLIC proca_core Eigen3::Eigen
  PRIVATE proca::geographiclib
)
