proca_add_test_suite(eval_tests
  SOURCES accuracy_table_test.cc benchmark_tables_test.cc error_curves_test.cc figure_images_test.cc
          map_view_test.cc
  LIBS proca_eval nlohmann_json::nlohmann_json
)
