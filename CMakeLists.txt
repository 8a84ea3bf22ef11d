cmake_minimum_required(VERSION 3.22)
project(proca VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Visual localization under changing appearance and occlusion")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Every module is also linked whole into the shared libproca.so
# (proca/CMakeLists.txt), so its objects must be position-independent.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Unity builds: each target's sources compiled 8 to a translation unit
# (CMake's default batch; -DCMAKE_UNITY_BUILD_BATCH_SIZE=N changes it), so
# the heavy headers (CLI11, nlohmann/json, spdlog, LibTorch, GoogleTest) are
# parsed once per batch, not once per file. A clean build took 9 m 40 s
# with one file per unit and 6 m 38 s with this (docs/testing.md).
# -DCMAKE_UNITY_BUILD=OFF gives one file per unit, for quick edit-rebuild
# cycles on a single file.
if(NOT DEFINED CMAKE_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Never -march=native: Debian's OpenGV, PCL and Ceres are built for baseline
# SSE2 and a different Eigen alignment breaks their ABI silently.
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

option(PROCA_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PROCA_BUILD_BENCH "Build the benchmarks (target bench runs them)" ON)
option(PROCA_BUILD_PYTHON "Build the Python module (import proca)" ON)
option(PROCA_BUILD_FUZZ "Build the libFuzzer targets (Clang; scripts/fuzz.sh)" OFF)
# Sanitizers for every target, e.g. address,undefined (scripts/sanitize.sh).
# Errors abort: a sanitizer finding fails the test that hit it.
set(PROCA_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list for every target")
if(PROCA_SANITIZE)
  add_compile_options(-fsanitize=${PROCA_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${PROCA_SANITIZE})
endif()
if(PROCA_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PROCA_BUILD_FUZZ needs Clang (libFuzzer): configure with CXX=clang++-14 CC=clang-14")
  endif()
  # Coverage feedback in every library the parsers live in.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(ProcaDependencies)
include(GNUInstallDirs)

# Modules along the data flow; each depends only on the ones above it.
#   core          errors, text I/O, atomic writes, locks, statistics
#   geometry      cameras, poses, pose error, ENU              (Eigen)
#   dataset       CMU-Seasons formats and reader, synthetic benchmark
#   mapping       COLMAP runner and models, map builder, map store
#   learning      PROCA in LibTorch: model, training, place encoder
#   retrieval     place descriptors and the image index (FAISS)
#   localization  features, 2D-3D matching, RANSAC PnP, refinement
#   eval          accuracy tables, figures, the COLMAP peer
#   proca         the library API (proca/proca.h): map, retriever, localizer
#   pipeline      the `proca` command line
set(PROCA_MODULES core geometry dataset mapping learning retrieval localization eval proca pipeline)
foreach(module IN LISTS PROCA_MODULES)
  add_subdirectory(${module})
endforeach()

if(PROCA_BUILD_PYTHON)
  # Debian's python3 and pybind11: a pyenv or venv interpreter earlier on
  # PATH would build a module for another ABI. Found here, before tests/,
  # which runs the module's tests with the same interpreter.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 REQUIRED CONFIG)
endif()

if(PROCA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PROCA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(examples)
if(PROCA_BUILD_PYTHON)
  add_subdirectory(python)
endif()
add_subdirectory(fuzz)
