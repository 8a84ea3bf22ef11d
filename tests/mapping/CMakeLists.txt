proca_add_test_suite(mapping_tests COST 50
  SOURCES colmap_model_io_test.cc gps_adjustment_test.cc map_export_test.cc map_store_test.cc point_cloud_test.cc
          two_view_geometry_test.cc vehicle_rotations_test.cc
  LIBS proca_mapping
)

# Drives the real colmap binary on the tiny benchmark (about a minute);
# renders the benchmark once for all its tests. The localization test and
# the library's (tests/proca/localizer_test.cc) live here because they need
# the map this suite builds.
proca_add_test_suite(mapping_builder_tests ONE_PROCESS COST 130
  SOURCES map_builder_test.cc map_localization_test.cc ${PROJECT_SOURCE_DIR}/tests/proca/localizer_test.cc
  LIBS proca_mapping proca_localization proca_eval proca_api nlohmann_json::nlohmann_json
)
target_include_directories(mapping_builder_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
