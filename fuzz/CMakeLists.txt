# Fuzz targets, one per parser of user input. Each reads its input as the
# file(s) the command would read and may reject it only with InputError.
#
# Every build: `fuzz_corpus_replay` runs every target once over each input
# of its committed corpus (fuzz/corpus/NAME: seeds and the inputs of crashes
# found and fixed), as the ctest `fuzz_corpus` — the regression test.
# PROCA_BUILD_FUZZ (Clang): NAME_fuzzer, libFuzzer binaries, and the target
# `fuzz` that runs each for PROCA_FUZZ_RUNS executions (scripts/fuzz.sh).
set(fuzzers
  pose_list:proca_dataset
  camera_list:proca_dataset
  image_header:proca_dataset
  nvm_model:proca_dataset
  gps_list:proca_mapping
  colmap_text:proca_mapping
  colmap_binary:proca_mapping
  map_store:proca_mapping
  export:proca_mapping
  float_matrix:proca_retrieval
  index_manifest:proca_retrieval
  training_labels:proca_learning
  rig_file:proca_localization
  localize_log:proca_pipeline
  shard_record:proca_pipeline
)

set(names "")
set(libs "")
set(replay_table "")
foreach(entry IN LISTS fuzzers)
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 lib)
  list(APPEND names ${name})
  list(APPEND libs ${lib})
  string(APPEND replay_table "FUZZ_TARGET(${name})\n")
endforeach()
list(REMOVE_DUPLICATES libs)

# The replay driver holds every target, each entry point renamed.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/fuzz_targets.inc "${replay_table}")
set(replay_sources corpus_replay.cc)
foreach(name IN LISTS names)
  set(copy ${CMAKE_CURRENT_BINARY_DIR}/replay_${name}.cc)
  file(WRITE ${copy} "#define LLVMFuzzerTestOneInput Fuzz_${name}\n#include \"${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzzer.cc\"\n")
  list(APPEND replay_sources ${copy})
endforeach()
add_executable(fuzz_corpus_replay ${replay_sources})
# One unit per target, as libFuzzer builds them (each renames one entry point).
set_target_properties(fuzz_corpus_replay PROPERTIES UNITY_BUILD OFF)
target_include_directories(fuzz_corpus_replay PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(fuzz_corpus_replay PRIVATE ${libs})
if(PROCA_BUILD_TESTS)
  add_test(NAME fuzz_corpus COMMAND fuzz_corpus_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
endif()

if(PROCA_BUILD_FUZZ)
  set(PROCA_FUZZ_RUNS 1000000 CACHE STRING "Executions per fuzz target in the fuzz target")
  set(targets "")
  foreach(entry IN LISTS fuzzers)
    string(REPLACE ":" ";" parts ${entry})
    list(GET parts 0 name)
    list(GET parts 1 lib)
    add_executable(${name}_fuzzer ${name}_fuzzer.cc)
    target_include_directories(${name}_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name}_fuzzer PRIVATE ${lib})
    target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
    list(APPEND targets ${name}_fuzzer)
  endforeach()
  add_custom_target(fuzz
    COMMAND ${CMAKE_COMMAND} -E env FUZZ_RUNS=${PROCA_FUZZ_RUNS}
            bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzers.sh ${CMAKE_CURRENT_BINARY_DIR} ${names}
    DEPENDS ${targets}
    USES_TERMINAL
    COMMENT "Fuzzing every parser (${PROCA_FUZZ_RUNS} executions each)")
endif()
