# proca_core: what every stage shares — the input-error type, line-oriented
# text files and atomic writes, output locks, summary statistics, a
# parallel-for, deterministic randomness, enum name tables and the heap's
# tuning for tensors. Standard library only (json_fields.h,
# header-only, reads integers with nlohmann for the stages that have it).
add_library(proca_core
  file_identity.cc
  heap_allocation.cc
  output_lock.cc
  statistics.cc
  text_io.cc
)
target_include_directories(proca_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(proca_core PUBLIC Threads::Threads)
