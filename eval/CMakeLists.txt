# proca_eval: the benchmark's file formats, the CMU-Seasons dataset reader
# and the embedded synthetic benchmark (eval/synth). Depends on
# proca_geometry; OpenCV is private (image files only).
add_library(proca_eval
  accuracy_table.cc
  figure_images.cc
  benchmark_tables.cc
  camera_list_io.cc
  cmu_conditions.cc
  cmu_dataset.cc
  image_header.cc
  output_lock.cc
  pose_list_io.cc
  text_io.cc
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
target_link_libraries(proca_eval
  PUBLIC proca_geometry
  PRIVATE spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads
          opencv_core opencv_imgproc opencv_imgcodecs
)
