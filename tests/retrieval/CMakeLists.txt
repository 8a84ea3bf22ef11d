proca_add_test_suite(retrieval_tests
  SOURCES place_index_test.cc
  LIBS proca_retrieval
)
