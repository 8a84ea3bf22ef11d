# One GoogleTest executable per module; the folders mirror the source tree.
include(GoogleTest)
set(PROCA_TEST_SUPPORT_DIR ${CMAKE_CURRENT_SOURCE_DIR})

function(proca_add_test_suite name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROCA_TEST_SUPPORT_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gmock GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(geometry)
add_subdirectory(eval)
add_subdirectory(mapping)
add_subdirectory(retrieval)
add_subdirectory(pipeline)
