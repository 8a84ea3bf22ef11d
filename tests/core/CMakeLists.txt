proca_add_test_suite(core_tests
  SOURCES text_io_test.cc json_fields_test.cc parallel_for_test.cc file_identity_test.cc
  LIBS proca_core
)
