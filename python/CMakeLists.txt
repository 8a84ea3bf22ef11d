# `import proca`: the library's Python module (pybind11), linked to
# libproca.so. Built into <build>/python (PYTHONPATH=<build>/python) and
# installed to PROCA_PYTHON_INSTALL_DIR under the prefix, which for
# /usr/local is on Debian's python3 path.
# Python3 and pybind11 are found in the top-level CMakeLists.txt.
# NO_EXTRAS: no link-time optimisation of the bindings (a serial 9 s link;
# the work is done in libproca.so, which is built without it).
pybind11_add_module(proca_python NO_EXTRAS proca_module.cc)
set_target_properties(proca_python PROPERTIES
  OUTPUT_NAME proca
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python
  # lib/python3.X/dist-packages -> lib/, where libproca.so is installed.
  INSTALL_RPATH "$ORIGIN/../..")
target_link_libraries(proca_python PRIVATE proca_shared)
# The module includes the tree's headers as the installed ones lay them out.
target_include_directories(proca_python PRIVATE ${PROJECT_SOURCE_DIR})

set(PROCA_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the Python module, under the prefix")
install(TARGETS proca_python LIBRARY DESTINATION ${PROCA_PYTHON_INSTALL_DIR})
