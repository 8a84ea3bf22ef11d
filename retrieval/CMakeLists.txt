# proca_retrieval: place descriptors and the image index. So far: the exact
# FAISS top-k index. Depends on proca_mapping for the reference images of a
# map; FAISS is private (it stays out of the public headers).
add_library(proca_retrieval
  place_index.cc
)
target_link_libraries(proca_retrieval
  PUBLIC proca_mapping
  PRIVATE faiss OpenMP::OpenMP_CXX
)
