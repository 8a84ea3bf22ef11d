# One GoogleTest executable per module; the folders mirror the source tree.
include(GoogleTest)
set(PROCA_TEST_SUPPORT_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# ONE_PROCESS: run the whole executable as one ctest test, for suites whose
# fixture is expensive to set up (ctest otherwise starts one process per
# test, and each would set the fixture up again).
function(proca_add_test_suite name)
  cmake_parse_arguments(ARG "ONE_PROCESS" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROCA_TEST_SUPPORT_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gmock GTest::gtest GTest::gtest_main)
  if(ARG_ONE_PROCESS)
    add_test(NAME ${name} COMMAND ${name})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# The test folders mirror the modules, one per module.
foreach(module IN LISTS PROCA_MODULES)
  add_subdirectory(${module})
endforeach()
