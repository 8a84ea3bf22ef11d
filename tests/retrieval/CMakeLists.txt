proca_add_test_suite(retrieval_tests
  SOURCES dense_sift_test.cc global_descriptor_test.cc hloc_descriptors_io_test.cc inner_product_scan_test.cc
          place_index_test.cc
          proca_descriptor_test.cc
          rerank_map_store_test.cc retrieval_index_test.cc view_shift_test.cc
  LIBS proca_retrieval faiss OpenMP::OpenMP_CXX opencv_core opencv_imgproc opencv_imgcodecs
)
