# proca_geometry: cameras, poses, pose error, the local ENU frame, and the
# fine localization stage (SIFT query features, descriptor matching,
# absolute pose). Eigen is public (in the headers); GeographicLib, OpenCV,
# OpenGV and Ceres are private.
add_library(proca_geometry
  absolute_pose.cc
  camera.cc
  descriptor_matching.cc
  geodetic.cc
  pose.cc
  pose_error.cc
  pose_refinement.cc
  query_localizer.cc
  sift_features.cc
)
target_include_directories(proca_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(proca_geometry
  PUBLIC Eigen3::Eigen
  PRIVATE proca::geographiclib opengv Ceres::ceres Threads::Threads
          opencv_core opencv_features2d opencv_imgcodecs
)
