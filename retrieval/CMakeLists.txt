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
  inner_product_scan.cc
  pca_whitening.cc
  place_index.cc
  proca_descriptor.cc
  retrieval_index.cc
  tiny_descriptor.cc
)
target_link_libraries(proca_retrieval
  PUBLIC proca_mapping proca_learning
  PRIVATE faiss OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json Threads::Threads
          opencv_core opencv_imgproc opencv_imgcodecs opencv_features2d
)

# proca_learning: the PROCA model, its training and the place encoder. The
# only target that compiles against LibTorch; its public headers
# (proca_config.h, training_data.h, proca_training.h, place_encoder.h) do
# not include torch.
add_library(proca_learning
  proca/checkpoint_archive.h
  proca/place_encoder.cc
  proca/place_labels.cc
  proca/proca_config.cc
  proca/proca_networks.cc
  proca/proca_run.cc
  proca/proca_trainer.cc
  proca/training_data.cc
  proca/translation_check.cc
)
target_link_libraries(proca_learning
  PUBLIC proca_eval
  PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs
)
target_include_directories(proca_learning PRIVATE ${TORCH_INCLUDE_DIRS})
