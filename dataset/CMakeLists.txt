# proca_dataset: the pipeline's input — the CMU-Seasons formats and dataset
# reader, image headers, and the embedded synthetic benchmark (synth/).
# OpenCV is private (image files only).
add_library(proca_dataset
  camera_list_io.cc
  cmu_conditions.cc
  cmu_dataset.cc
  color_image.cc
  image_header.cc
  nvm_model_io.cc
  pose_list_io.cc
  retrieval_pairs_io.cc
  synth/benchmark_files.cc
  synth/benchmark_plan.cc
  synth/conditions.cc
  synth/image_files.cc
  synth/procedural_textures.cc
  synth/rasterizer.cc
  synth/render.cc
  synth/route.cc
  synth/scene.cc
  synth/scene_export.cc
  synth/scene_mesh.cc
  synth/synth.cc
  synth/texture.cc
  synth/traversal.cc
  synth/world.cc
)
target_link_libraries(proca_dataset
  PUBLIC proca_geometry
  PRIVATE spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads
          opencv_core opencv_imgproc opencv_imgcodecs
)
