# proca_eval: the benchmark's file formats, the CMU-Seasons dataset reader
# and (later) the synthetic world and the accuracy tables. Depends on
# proca_geometry only.
add_library(proca_eval
  camera_list_io.cc
  cmu_dataset.cc
  pose_list_io.cc
  text_io.cc
)
target_link_libraries(proca_eval
  PUBLIC proca_geometry
  PRIVATE spdlog::spdlog
)
