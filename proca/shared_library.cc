// libproca.so's one source: the library itself is the modules' static
// archives linked whole (proca/CMakeLists.txt), and CMake asks for a source.
