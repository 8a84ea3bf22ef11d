# proca_localization: the fine stage — SIFT query features, descriptor
# matching, OpenGV RANSAC PnP, Ceres pose refinement and covariance, the map's 2D-3D
# candidates and the query localizer that runs them per retrieved image;
# the query rig and its pose from all its cameras (GP3P); the sequence prior that
# narrows a traversal's next query to where it can be, and per-query priors from a file.
# OpenCV, OpenGV and Ceres are private.
add_library(proca_localization
  absolute_pose.cc
  descriptor_matching.cc
  map_candidates.cc
  pose_covariance.cc
  position_priors.cc
  pose_refinement.cc
  pose_solver_steps.cc
  query_localizer.cc
  query_rig.cc
  rig_absolute_pose.cc
  sequence_prior.cc
  sift_features.cc
)
target_link_libraries(proca_localization
  PUBLIC proca_mapping
  PRIVATE opengv Ceres::ceres Threads::Threads
          opencv_core opencv_features2d opencv_imgcodecs
)
