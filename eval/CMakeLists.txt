# proca_eval: the last stage — accuracy at the benchmark's thresholds,
# grouped into its tables (Markdown, CSV, JSON, HTML), the report's figure
# images, and the COLMAP peer's registration (the baseline scored beside
# PROCA), and the 3D view of maps and queries. OpenCV is private (figure
# images and the view's thumbnails only).

# The view's page and script are compiled in (map_view_page.cc, generated),
# so the executable writes them wherever it runs; cmake re-runs when they
# change.
set(PROCA_VIEW_PAGE ${CMAKE_CURRENT_SOURCE_DIR}/map_view_page)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROCA_VIEW_PAGE}/index.html ${PROCA_VIEW_PAGE}/view.js)
file(READ ${PROCA_VIEW_PAGE}/index.html PROCA_VIEW_HTML)
file(READ ${PROCA_VIEW_PAGE}/view.js PROCA_VIEW_JS)
configure_file(${PROCA_VIEW_PAGE}/map_view_page.cc.in ${CMAKE_CURRENT_BINARY_DIR}/map_view_page.cc @ONLY)

# Where three.js is taken from at run time (Debian's libjs-three).
set(PROCA_THREE_JS_DIR /usr/share/javascript/three CACHE PATH "three.js r111 (libjs-three): three.min.js and examples/js/")

add_library(proca_eval
  accuracy_table.cc
  benchmark_tables.cc
  colmap_registration.cc
  error_curves.cc
  figure_images.cc
  map_view.cc
  ${CMAKE_CURRENT_BINARY_DIR}/map_view_page.cc
)
target_compile_definitions(proca_eval PRIVATE PROCA_THREE_JS_DIR="${PROCA_THREE_JS_DIR}")
target_link_libraries(proca_eval
  PUBLIC proca_mapping
  PRIVATE spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads
          opencv_core opencv_imgproc opencv_imgcodecs
)
