# proca_mapping: reference maps (COLMAP model and database I/O, the map
# store). Depends on proca_eval for the dataset layout.
add_library(proca_mapping INTERFACE)
target_link_libraries(proca_mapping INTERFACE proca_eval)
