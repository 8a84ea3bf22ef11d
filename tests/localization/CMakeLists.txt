proca_add_test_suite(localization_tests
  SOURCES absolute_pose_test.cc descriptor_matching_test.cc query_rig_test.cc rig_absolute_pose_test.cc
          pose_covariance_test.cc position_priors_test.cc sequence_prior_test.cc
          sift_features_test.cc
  # OpenGV is linked here to check our convention against its real solver.
  LIBS proca_localization opengv
)
