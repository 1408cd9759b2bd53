# Behaviour tests of the qrecover-sim program (python3 drives the real binary).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
foreach(case help bad_flags train_csv experiment_json deterministic qtable corrupt_qtable)
  add_test(NAME simulator_cli.${case}
    COMMAND Python3::Interpreter "${CMAKE_CURRENT_SOURCE_DIR}/cli_cases.py"
            $<TARGET_FILE:qrecover-sim> ${case} "${CMAKE_CURRENT_BINARY_DIR}/work_${case}")
  set_tests_properties(simulator_cli.${case} PROPERTIES LABELS "simulator_cli" TIMEOUT 300)
endforeach()
