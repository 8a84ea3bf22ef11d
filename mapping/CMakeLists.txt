# proca_mapping: reference maps. COLMAP 3.8 sparse models (text and binary)
# and its database (SQLite), the COLMAP subprocess runner, the map builder
# from known poses or GPS, the map store and its point cloud (PCL, private).
add_library(proca_mapping
  camera_rig.cc
  colmap_database.cc
  colmap_model_io.cc
  colmap_runner.cc
  gps_adjustment.cc
  map_builder.cc
  map_export.cc
  map_input.cc
  map_store.cc
  model_orientation.cc
  point_cloud.cc
  two_view_geometry.cc
  vehicle_rotations.cc
)
target_link_libraries(proca_mapping
  PUBLIC proca_dataset
  PRIVATE SQLite::SQLite3 Ceres::ceres ${PCL_LIBRARIES}
)
# PCL only in point_cloud.cc; its include folders stay private.
target_include_directories(proca_mapping SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(proca_mapping PRIVATE ${PCL_DEFINITIONS})
