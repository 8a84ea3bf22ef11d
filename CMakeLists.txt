cmake_minimum_required(VERSION 3.22)
project(proca VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Visual localization under changing appearance and occlusion")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Never -march=native: Debian's OpenGV, PCL and Ceres are built for baseline
# SSE2 and a different Eigen alignment breaks their ABI silently.
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

option(PROCA_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PROCA_BUILD_BENCH "Build the benchmarks (target bench runs them)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(ProcaDependencies)

# Modules, in dependency order: each depends only on the ones above it.
#   geometry   cameras, poses, pose error                     (Eigen, OpenGV)
#   eval       CMU-Seasons formats, dataset reader, metrics   (geometry)
#   mapping    reference maps                                 (eval)
#   retrieval  place descriptors and the image index          (mapping)
#   pipeline   the `proca` command line                       (retrieval)
add_subdirectory(geometry)
add_subdirectory(eval)
add_subdirectory(mapping)
add_subdirectory(retrieval)
add_subdirectory(pipeline)

if(PROCA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PROCA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
