proca_add_test_suite(eval_tests
  SOURCES camera_list_io_test.cc cmu_dataset_test.cc pose_list_io_test.cc text_io_test.cc
          synth/rasterizer_test.cc synth/synth_test.cc
  LIBS proca_eval nlohmann_json::nlohmann_json
)

# Drives the real colmap binary; slower than the rest (about half a minute).
proca_add_test_suite(synth_colmap_tests
  SOURCES synth/synth_colmap_test.cc
  LIBS proca_eval proca_mapping SQLite::SQLite3
)
