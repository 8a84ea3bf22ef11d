# proca_learning: the PROCA model, its training, the place labels and the
# place encoder. The only target that compiles against LibTorch; its public
# headers (proca_config.h, training_data.h, proca_training.h,
# place_encoder.h, place_labels.h, translation_check.h, checkpoint_selection.h) do not include torch.
add_library(proca_learning
  checkpoint_archive.h
  checkpoint_selection.cc
  place_encoder.cc
  place_labels.cc
  proca_config.cc
  proca_networks.cc
  proca_run.cc
  proca_trainer.cc
  training_data.cc
  translation_check.cc
  zip_crc.cc
)
target_link_libraries(proca_learning
  PUBLIC proca_dataset
  PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs
)
target_include_directories(proca_learning PRIVATE ${TORCH_INCLUDE_DIRS})
