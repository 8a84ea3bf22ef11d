# proca_mapping: reference maps. COLMAP 3.8 sparse models (text and binary)
# and its database (SQLite), the COLMAP subprocess runner, the map builder
# and the map store. Depends on proca_eval for the dataset layout and text
# I/O.
add_library(proca_mapping
  colmap_database.cc
  colmap_model_io.cc
  colmap_runner.cc
  map_builder.cc
  map_store.cc
)
target_link_libraries(proca_mapping
  PUBLIC proca_eval
  PRIVATE SQLite::SQLite3
)
