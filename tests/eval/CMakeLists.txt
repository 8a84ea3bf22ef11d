proca_add_test_suite(eval_tests
  SOURCES accuracy_table_test.cc benchmark_tables_test.cc figure_images_test.cc camera_list_io_test.cc cmu_conditions_test.cc cmu_dataset_test.cc image_header_test.cc pose_list_io_test.cc text_io_test.cc
          synth/rasterizer_test.cc
  LIBS proca_eval
)

# Renders the tiny preset once for all its tests.
proca_add_test_suite(synth_tests ONE_PROCESS
  SOURCES synth/synth_test.cc
  LIBS proca_eval nlohmann_json::nlohmann_json
)
