proca_add_test_suite(geometry_tests
  SOURCES absolute_pose_test.cc camera_test.cc descriptor_matching_test.cc geodetic_test.cc pose_test.cc
          pose_error_test.cc sift_features_test.cc
  # OpenGV is linked here to check our convention against its real solver.
  LIBS proca_geometry opengv
)
