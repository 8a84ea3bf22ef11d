# proca_api: the library a program embeds (one header, proca/proca.h): a
# map, a retrieval index behind one interface, and the localizer that
# composes retrieval, re-ranking, the fine stage, the rig and the sequence
# prior. The command line is a layer on top of it.
add_library(proca_api
  localizer.cc
  localizer_config.cc
  query_set.cc
  retriever.cc
)
target_link_libraries(proca_api
  PUBLIC proca_retrieval proca_localization
  PRIVATE spdlog::spdlog
)

# libproca.so for programs outside this tree: the modules up to this one,
# whole, behind `find_package(proca)` and `proca::proca` (cmake --install).
# Their dependencies (OpenCV, Ceres, OpenGV, FAISS, LibTorch, PCL, SQLite)
# stay private to it: a program needs Eigen's headers and nothing else.
add_library(proca_shared SHARED shared_library.cc)
set_target_properties(proca_shared PROPERTIES
  OUTPUT_NAME proca EXPORT_NAME proca
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
# The archives go in whole (every object, used by the API or not: a program
# may call any public function), then once more as targets for their own
# dependencies. (CMake's WHOLE_ARCHIVE feature refuses a library that also
# comes in through another module's dependencies.)
set(proca_library_modules proca_api proca_localization proca_retrieval proca_learning proca_mapping proca_dataset
    proca_geometry proca_core)
set(proca_whole_archives -Wl,--whole-archive)
foreach(module IN LISTS proca_library_modules)
  list(APPEND proca_whole_archives $<TARGET_FILE:${module}>)
endforeach()
list(APPEND proca_whole_archives -Wl,--no-whole-archive)
target_link_libraries(proca_shared
  PRIVATE ${proca_whole_archives} ${proca_library_modules}
  PUBLIC Eigen3::Eigen Threads::Threads
)
# The headers proca/proca.h includes, and the ones they include, in the
# tree's layout under include/proca/ (the install test compiles against them).
set(PROCA_PUBLIC_HEADERS
  core/input_error.h dataset/color_image.h
  geometry/camera.h geometry/geodetic.h geometry/pose.h geometry/pose_error.h
  localization/absolute_pose.h localization/descriptor_matching.h localization/pose_covariance.h
  localization/pose_refinement.h localization/query_localizer.h localization/query_rig.h
  localization/sequence_prior.h localization/sift_features.h
  mapping/map_store.h
  proca/localizer.h proca/localizer_config.h proca/proca.h proca/query_set.h proca/retriever.h
  retrieval/global_descriptor.h retrieval/gray_image.h retrieval/view_shift.h
)
target_include_directories(proca_shared INTERFACE $<INSTALL_INTERFACE:include/proca>)

include(CMakePackageConfigHelpers)
foreach(header IN LISTS PROCA_PUBLIC_HEADERS)
  get_filename_component(folder ${header} DIRECTORY)
  install(FILES ${PROJECT_SOURCE_DIR}/${header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/proca/${folder})
endforeach()
install(TARGETS proca_shared EXPORT proca-targets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/proca)
install(EXPORT proca-targets NAMESPACE proca:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/proca)
configure_package_config_file(proca-config.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/proca-config.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/proca)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/proca-config-version.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/proca-config.cmake ${CMAKE_CURRENT_BINARY_DIR}/proca-config-version.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/proca)
