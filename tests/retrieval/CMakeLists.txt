proca_add_test_suite(retrieval_tests
  SOURCES dense_sift_test.cc global_descriptor_test.cc inner_product_scan_test.cc place_index_test.cc
          proca_descriptor_test.cc
          retrieval_index_test.cc
  LIBS proca_retrieval faiss OpenMP::OpenMP_CXX opencv_core opencv_imgproc opencv_imgcodecs
)

# PROCA in LibTorch: each torch test file costs ~30 s to compile.
proca_add_test_suite(proca_learning_tests
  SOURCES proca/training_data_test.cc proca/place_labels_test.cc proca/proca_networks_test.cc proca/proca_trainer_test.cc
          proca/translation_check_test.cc
  LIBS proca_learning ${TORCH_LIBRARIES} opencv_core opencv_imgproc opencv_imgcodecs
)
