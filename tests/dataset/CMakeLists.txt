proca_add_test_suite(dataset_tests
  SOURCES camera_list_io_test.cc cmu_conditions_test.cc cmu_dataset_test.cc image_header_test.cc nvm_model_io_test.cc
          pose_list_io_test.cc retrieval_pairs_io_test.cc
          synth/rasterizer_test.cc
  LIBS proca_dataset
)

# Renders the tiny preset once for all its tests.
proca_add_test_suite(synth_tests ONE_PROCESS
  SOURCES synth/synth_test.cc
  LIBS proca_dataset nlohmann_json::nlohmann_json
)
