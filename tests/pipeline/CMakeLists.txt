proca_add_test_suite(pipeline_tests
  SOURCES cli_test.cc cli_map_checks.cc query_shard_test.cc output_input_test.cc
  LIBS proca_pipeline CLI11::CLI11 SQLite::SQLite3
)

# Two trainings and ten recall runs (about 2 minutes): COST so that a fresh
# build, with no timings of earlier runs, starts it early.
proca_add_test_suite(place_code_tests COST 150
  SOURCES place_code_test.cc
  LIBS proca_pipeline nlohmann_json::nlohmann_json
)

# The installed executable itself, as a user runs it.
add_test(NAME proca_executable_help COMMAND proca --help)
set_tests_properties(proca_executable_help PROPERTIES PASS_REGULAR_EXPRESSION "localize")
add_test(NAME proca_executable_version COMMAND proca --version)
set_tests_properties(proca_executable_version PROPERTIES
  PASS_REGULAR_EXPRESSION "^proca ${PROJECT_VERSION}")
add_test(NAME proca_executable_unknown_command COMMAND proca no-such-command)
set_tests_properties(proca_executable_unknown_command PROPERTIES WILL_FAIL TRUE)

# `proca demo` on the tiny preset, end to end (about 3 minutes).
proca_add_test_suite(demo_tests COST 400 PROCESSORS 2
  SOURCES demo_test.cc
  LIBS proca_pipeline nlohmann_json::nlohmann_json
)
target_compile_definitions(demo_tests PRIVATE
  PROCA_VIEW_BROWSER_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/view_browser_check.sh")

# localize --shard and proca merge on the tiny preset (about a minute).
proca_add_test_suite(shard_merge_tests
  SOURCES shard_merge_test.cc
  LIBS proca_pipeline nlohmann_json::nlohmann_json
)

# SIGKILL at random points of train, map, index and localize (tiny
# preset), then re-run: the results equal an uninterrupted run's and no
# child process outlives a killed command (about 2 minutes).
add_test(NAME kill_resume
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume_test.sh $<TARGET_FILE:proca> ${CMAKE_CURRENT_BINARY_DIR}/kill_resume)
set_tests_properties(kill_resume PROPERTIES ENVIRONMENT ${PROCA_TEST_ENVIRONMENT} TIMEOUT 1200 COST 90)

# scripts/slurm/ on a real one-machine Slurm cluster (munged, slurmctld,
# slurmd in a temporary folder): the tiny benchmark as job arrays, the
# merged parts equal to one process's poses (about 2 minutes). Skipped
# (exit 77) without root or without the Slurm packages.
add_test(NAME slurm_local_cluster
  COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/slurm/local-cluster.sh $<TARGET_FILE:proca> ${CMAKE_CURRENT_BINARY_DIR}/slurm_local_cluster)
set_tests_properties(slurm_local_cluster PROPERTIES ENVIRONMENT ${PROCA_TEST_ENVIRONMENT} TIMEOUT 1200 SKIP_RETURN_CODE 77 COST 120)

# Rule 3 of docs/formats.md on the tiny preset: every command writing files
# under a full disk (ulimit -f at three sizes) leaves its output whole or
# absent, and a symlink planted at any name it writes is never followed out
# of the output (about two minutes).
add_test(NAME output_rules
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/output_rules_test.sh $<TARGET_FILE:proca> ${CMAKE_CURRENT_BINARY_DIR}/output_rules)
set_tests_properties(output_rules PROPERTIES ENVIRONMENT ${PROCA_TEST_ENVIRONMENT} TIMEOUT 900 COST 115)
# The same for the commands writing a folder they resume (synth, map,
# train, figures, demo): a failed run leaves no temporary or lock, and the
# next run ends as an unlimited one (about two minutes).
add_test(NAME output_rules_folders
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/output_rules_folders_test.sh $<TARGET_FILE:proca> ${CMAKE_CURRENT_BINARY_DIR}/output_rules_folders)
set_tests_properties(output_rules_folders PROPERTIES ENVIRONMENT ${PROCA_TEST_ENVIRONMENT} TIMEOUT 900 COST 125)

# `proca view` on the tiny preset opened in headless Chromium: the counts
# the page drew equal the map's and the submission's, and its canvas is
# not blank (about a minute). Skipped (exit 77) without Chromium.
add_test(NAME view_browser
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/view_browser_test.sh $<TARGET_FILE:proca> ${CMAKE_CURRENT_BINARY_DIR}/view_browser)
set_tests_properties(view_browser PROPERTIES ENVIRONMENT ${PROCA_TEST_ENVIRONMENT} TIMEOUT 600 SKIP_RETURN_CODE 77 COST 60)

# hloc's pairs and HDF5 global descriptors written by `proca pairs`, read
# back with h5py and by `localize --retrieval pairs` (about a minute).
add_test(NAME hloc_files
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/pairs_test.sh $<TARGET_FILE:proca> ${CMAKE_CURRENT_BINARY_DIR}/hloc_files)
set_tests_properties(hloc_files PROPERTIES ENVIRONMENT ${PROCA_TEST_ENVIRONMENT} TIMEOUT 900 COST 50)
