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

# Modules along the data flow; each depends only on the ones above it.
#   core          errors, text I/O, atomic writes, locks, statistics
#   geometry      cameras, poses, pose error, ENU              (Eigen)
#   dataset       CMU-Seasons formats and reader, synthetic benchmark
#   mapping       COLMAP runner and models, map builder, map store
#   learning      PROCA in LibTorch: model, training, place encoder
#   retrieval     place descriptors and the image index (FAISS)
#   localization  features, 2D-3D matching, RANSAC PnP, refinement
#   eval          accuracy tables, figures, the COLMAP peer
#   pipeline      the `proca` command line
set(PROCA_MODULES core geometry dataset mapping learning retrieval localization eval pipeline)
foreach(module IN LISTS PROCA_MODULES)
  add_subdirectory(${module})
endforeach()

if(PROCA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PROCA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
