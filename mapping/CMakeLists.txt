# proca_mapping: reference maps. So far: COLMAP sparse models (text and
# binary). Depends on proca_eval for the dataset layout and text I/O.
add_library(proca_mapping
  colmap_model_io.cc
)
target_link_libraries(proca_mapping PUBLIC proca_eval)
