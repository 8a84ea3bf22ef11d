# proca_retrieval: whole-image place descriptors (tiny, DenseVLAD; PROCA's
# place code with the training issue), their learned parameters, and the
# image index. Depends on proca_mapping for the reference images of a map;
# FAISS and OpenCV are private (they stay out of the public headers).
add_library(proca_retrieval
  dense_sift.cc
  densevlad_descriptor.cc
  float_matrix_io.cc
  global_descriptor.cc
  gray_image.cc
  pca_whitening.cc
  place_index.cc
  retrieval_index.cc
  tiny_descriptor.cc
)
target_link_libraries(proca_retrieval
  PUBLIC proca_mapping
  PRIVATE faiss OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json Threads::Threads
          opencv_core opencv_imgproc opencv_imgcodecs opencv_features2d
)
