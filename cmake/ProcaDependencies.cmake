# Finds every Debian 12 package proca links against, once, so that modules
# only name targets. scripts/install-deps.sh installs all of them; the notes
# are the traps listed in docs/dependencies.md.

find_package(Eigen3 3.3 REQUIRED NO_MODULE)  # Eigen3::Eigen
find_package(opengv REQUIRED)                # opengv (no namespace)
find_package(Ceres REQUIRED)                 # Ceres::ceres
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d)
find_package(spdlog REQUIRED)                # spdlog::spdlog (system fmt)
find_package(CLI11 REQUIRED)                 # CLI11::CLI11
find_package(nlohmann_json 3 REQUIRED)       # nlohmann_json::nlohmann_json
find_package(SQLite3 REQUIRED)               # SQLite::SQLite3
find_package(Threads REQUIRED)

# FAISS links OpenMP, but its package config does not look for it.
find_package(OpenMP REQUIRED)
find_package(faiss REQUIRED)                 # faiss (static)

# GeographicLib ships a find module, not a config file; it sets variables.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
if(NOT TARGET proca::geographiclib)
  add_library(proca::geographiclib INTERFACE IMPORTED)
  target_include_directories(proca::geographiclib INTERFACE ${GeographicLib_INCLUDE_DIRS})
  target_link_libraries(proca::geographiclib INTERFACE ${GeographicLib_LIBRARIES})
endif()

# HDF5's C library (Debian's serial build) for hloc's global descriptors:
# the target hdf5::hdf5.
find_package(HDF5 REQUIRED COMPONENTS C)

# PCL without `io`: io drags in VTK and Qt. Point clouds are written as PLY
# by proca itself.
find_package(PCL 1.12 REQUIRED COMPONENTS common kdtree search filters)

# LibTorch (CPU). Link ${TORCH_LIBRARIES} only from the .cc-only targets
# that need it: one translation unit with <torch/torch.h> costs ~26 s.
find_package(Torch REQUIRED)

if(PROCA_BUILD_TESTS)
  find_package(GTest REQUIRED)               # GTest::gtest, GTest::gtest_main
endif()
