proca_add_test_suite(geometry_tests
  SOURCES camera_test.cc geodetic_test.cc pose_test.cc pose_error_test.cc
  LIBS proca_geometry
)
