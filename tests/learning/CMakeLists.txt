# PROCA in LibTorch: each torch test file costs ~30 s to compile.
proca_add_test_suite(learning_tests
  SOURCES training_data_test.cc place_labels_test.cc proca_networks_test.cc proca_trainer_test.cc
          translation_check_test.cc checkpoint_selection_test.cc
  LIBS proca_learning ${TORCH_LIBRARIES} opencv_core opencv_imgproc opencv_imgcodecs
)
