# The programs that link proca. Built with the tree (against its static
# modules), or on their own against an installed proca:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=PREFIX
cmake_minimum_required(VERSION 3.22)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  project(proca_examples LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  find_package(proca REQUIRED)
  set(proca_library proca::proca)
else()
  set(proca_library proca_api)
endif()

add_executable(localize_one localize_one.cc)
target_link_libraries(localize_one PRIVATE ${proca_library})
