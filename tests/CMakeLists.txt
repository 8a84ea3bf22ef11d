# One GoogleTest executable per module; the folders mirror the source tree.
include(GoogleTest)
set(PROCA_TEST_SUPPORT_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# The suite runs as `ctest -j2`. libtorch's OpenMP threads spin while they
# wait for work; beside another test on two cores that spinning slowed the
# demo test from 329 s (alone) to over 900 s, so tests wait passively.
set(PROCA_TEST_ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")

# Every test executable's main: GoogleTest's, after the heap tuning that
# proca's own main makes (support/test_main.cc).
add_library(proca_test_main STATIC support/test_main.cc)
target_link_libraries(proca_test_main PUBLIC proca_core GTest::gtest)

# ONE_PROCESS: run the whole executable as one ctest test, for suites whose
# fixture is expensive to set up (ctest otherwise starts one process per
# test, and each would set the fixture up again).
# COST: about how many seconds its tests take. `ctest -j2` starts the
# costliest first, so that a long test does not run alone at the end (a
# fresh build has no timings of earlier runs to order by).
# PROCESSORS: cores its tests keep busy (default 1); `ctest -j2` runs a
# test of 2 alone.
function(proca_add_test_suite name)
  cmake_parse_arguments(ARG "ONE_PROCESS" "COST;PROCESSORS" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROCA_TEST_SUPPORT_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} proca_test_main GTest::gmock GTest::gtest)
  if(NOT ARG_COST)
    set(ARG_COST 0)
  endif()
  if(NOT ARG_PROCESSORS)
    set(ARG_PROCESSORS 1)
  endif()
  set(properties COST ${ARG_COST} PROCESSORS ${ARG_PROCESSORS} ENVIRONMENT ${PROCA_TEST_ENVIRONMENT})
  if(ARG_ONE_PROCESS)
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES ${properties})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
  endif()
endfunction()

# The test folders mirror the modules, one per module.
foreach(module IN LISTS PROCA_MODULES)
  add_subdirectory(${module})
endforeach()
if(PROCA_BUILD_PYTHON)
  add_subdirectory(python)
endif()
