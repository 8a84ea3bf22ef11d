proca_add_test_suite(pipeline_tests
  SOURCES cli_test.cc
  LIBS proca_pipeline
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
proca_add_test_suite(demo_tests
  SOURCES demo_test.cc
  LIBS proca_pipeline nlohmann_json::nlohmann_json
)
