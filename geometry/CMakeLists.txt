# proca_geometry: cameras, poses, pose error and the local ENU frame.
# Eigen is public (in the headers); GeographicLib is private.
add_library(proca_geometry
  camera.cc
  geodetic.cc
  pose.cc
  pose_error.cc
)
target_include_directories(proca_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(proca_geometry
  PUBLIC Eigen3::Eigen
  PRIVATE proca::geographiclib
)
