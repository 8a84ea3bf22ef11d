# proca_eval: the last stage — accuracy at the benchmark's thresholds,
# grouped into its tables (Markdown, CSV, JSON, HTML), the report's figure
# images, and the COLMAP peer's registration (the baseline scored beside
# PROCA). OpenCV is private (figure images only).
add_library(proca_eval
  accuracy_table.cc
  benchmark_tables.cc
  colmap_registration.cc
  error_curves.cc
  figure_images.cc
)
target_link_libraries(proca_eval
  PUBLIC proca_mapping
  PRIVATE spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads
          opencv_core opencv_imgproc opencv_imgcodecs
)
