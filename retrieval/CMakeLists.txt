# proca_retrieval: place descriptors and the image index. Depends on
# proca_mapping for the reference images of a map.
add_library(proca_retrieval INTERFACE)
target_link_libraries(proca_retrieval INTERFACE proca_mapping)
