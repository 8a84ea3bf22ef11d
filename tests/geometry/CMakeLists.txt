proca_add_test_suite(geometry_tests
  SOURCES camera_test.cc geodetic_test.cc pose_test.cc pose_error_test.cc
  # OpenGV is linked here to check our pose convention against its real solver.
  LIBS proca_geometry opengv
)
