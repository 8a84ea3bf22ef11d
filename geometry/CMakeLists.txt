# proca_geometry: cameras, poses and pose error. Depends on Eigen only in its
# headers; nothing above it is visible here.
add_library(proca_geometry
  camera.cc
  pose.cc
  pose_error.cc
)
target_include_directories(proca_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(proca_geometry PUBLIC Eigen3::Eigen)
