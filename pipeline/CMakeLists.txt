# proca_pipeline: the command line that composes every module; the `proca`
# executable is a thin main() around it.
configure_file(version.cc.in ${CMAKE_CURRENT_BINARY_DIR}/version.cc @ONLY)

add_library(proca_pipeline
  baseline_command.cc
  cli.cc
  demo_command.cc
  descriptor_cli.cc
  eval_command.cc
  export_command.cc
  figures_command.cc
  frame_localization.cc
  html_report.cc
  index_command.cc
  localize_command.cc
  localize_log.cc
  map_command.cc
  merge_command.cc
  option_checks.cc
  pairs_command.cc
  path_options.cc
  progress_bar.cc
  query_options.cc
  query_shard.cc
  recall_command.cc
  synth_command.cc
  train_command.cc
  translate_command.cc
  view_command.cc
  ${CMAKE_CURRENT_BINARY_DIR}/version.cc
)
target_link_libraries(proca_pipeline
  PUBLIC proca_api proca_retrieval proca_localization proca_eval
  PRIVATE CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json
)

add_executable(proca main.cc)
target_link_libraries(proca PRIVATE proca_pipeline)
install(TARGETS proca RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
