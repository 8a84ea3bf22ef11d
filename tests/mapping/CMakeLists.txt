proca_add_test_suite(mapping_tests
  SOURCES colmap_model_io_test.cc
  LIBS proca_mapping
)
