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
