# Reliability tests (ctest label `reliability`): the table file format, atomic saves, crashes,
# disk-full and unwritable directories, the fuzz corpus, and (with the simulator) the CLI.

function(qrecover_add_reliability_test name)
  add_executable(reliability.${name} test_${name}.cpp ${ARGN})
  target_link_libraries(reliability.${name} PRIVATE qrecover_catch_main)
  target_include_directories(reliability.${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  qrecover_set_warnings(reliability.${name})
  add_test(NAME reliability.${name} COMMAND reliability.${name})
  set_tests_properties(reliability.${name} PROPERTIES LABELS "reliability")
endfunction()

qrecover_add_reliability_test(table_file_rejects)
qrecover_add_reliability_test(table_file_roundtrip)
qrecover_add_reliability_test(atomic_save)
qrecover_add_reliability_test(crash_during_save)
qrecover_add_reliability_test(no_silent_nan)
qrecover_add_reliability_test(table_lock)
qrecover_add_reliability_test(hostile_files)
qrecover_add_reliability_test(table_limits)
qrecover_add_reliability_test(swap_during_save)

# The fuzz target replayed over its seed corpus with the ordinary compiler (the libFuzzer
# build itself is tests/fuzz/run.sh, which needs clang).
add_executable(reliability_fuzz_replay ../fuzz/fuzz_table_loader.cpp ../fuzz/replay_main.cpp)
target_link_libraries(reliability_fuzz_replay PRIVATE qrecover::qrecover)
qrecover_set_warnings(reliability_fuzz_replay)
add_test(NAME reliability.fuzz_corpus_replay
         COMMAND reliability_fuzz_replay "${CMAKE_CURRENT_SOURCE_DIR}/../fuzz/corpus")
set_tests_properties(reliability.fuzz_corpus_replay PROPERTIES LABELS "reliability")

# CLI-level checks of `qrecover-sim train --qtable` / `inspect`. The examples are configured
# before tests/, so qrecover-sim is known here when it is built.
if(TARGET qrecover-sim)
  find_program(QRECOVER_PYTHON3 python3)
  if(QRECOVER_PYTHON3)
    add_test(NAME reliability.cli_table_file
             COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/cli_table_file.sh" "$<TARGET_FILE:qrecover-sim>")
    set_tests_properties(reliability.cli_table_file PROPERTIES LABELS "reliability" TIMEOUT 600)
    # The holes a deliberate attack found (issue 12), one case each.
    add_test(NAME reliability.cli_hostile
             COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/cli_hostile.sh" "$<TARGET_FILE:qrecover-sim>")
    set_tests_properties(reliability.cli_hostile PROPERTIES LABELS "reliability" TIMEOUT 600)
    # Round 2 (issue 23): the backup, the lock, the cleanup, the streams and the flags. Case 2
    # preloads a library that swaps the table for a link right before a save's rename; it is
    # built without sanitizers (it is loaded before their runtime).
    add_library(reliability_swap_preload MODULE swap_preload.cpp)
    target_link_libraries(reliability_swap_preload PRIVATE ${CMAKE_DL_LIBS})
    target_compile_options(reliability_swap_preload PRIVATE -fno-sanitize=all)
    target_link_options(reliability_swap_preload PRIVATE -fno-sanitize=all)
    qrecover_set_warnings(reliability_swap_preload)
    add_test(NAME reliability.cli_hostile2
             COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/cli_hostile2.sh" "$<TARGET_FILE:qrecover-sim>")
    set_tests_properties(
      reliability.cli_hostile2
      PROPERTIES LABELS "reliability" TIMEOUT 300
                 ENVIRONMENT "QRECOVER_SWAP_PRELOAD=$<TARGET_FILE:reliability_swap_preload>")
  else()
    message(STATUS "reliability.cli_table_file needs python3: not added")
  endif()
endif()
