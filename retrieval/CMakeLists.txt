# proca_retrieval: whole-image place descriptors (tiny, DenseVLAD, PROCA's
# place code through proca_learning's encoder), their learned parameters,
# and the image index. The reference images come from a map (proca_mapping);
# hloc's HDF5 global descriptors are written and read here too.
# FAISS, OpenCV and HDF5 are private (they stay out of the public headers).
add_library(proca_retrieval
  dense_sift.cc
  densevlad_descriptor.cc
  float_matrix_io.cc
  global_descriptor.cc
  gray_image.cc
  hloc_descriptors_io.cc
  inner_product_scan.cc
  pca_whitening.cc
  place_index.cc
  proca_descriptor.cc
  rerank_map_store.cc
  retrieval_index.cc
  tiny_descriptor.cc
  view_shift.cc
)
# Without errno, sqrt is one instruction and dense SIFT's per-pixel and
# per-descriptor loops vectorise (no value changes: sqrt is exact either way).
set_source_files_properties(dense_sift.cc PROPERTIES COMPILE_OPTIONS -fno-math-errno)
target_link_libraries(proca_retrieval
  PUBLIC proca_mapping proca_learning
  PRIVATE faiss OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json Threads::Threads hdf5::hdf5
          opencv_core opencv_imgproc opencv_imgcodecs opencv_features2d
)
