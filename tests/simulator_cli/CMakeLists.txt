# Behaviour tests of the qrecover-sim program (python3 drives the real binary).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
# cli_cases.py: the program, its flags and its files; cli_cases_robot.py: the simulated robot.
foreach(case help bad_flags train_csv experiment_json deterministic qtable corrupt_qtable plots
             robot:latency robot:readapt robot:shuttle robot:lane robot:lane_latency
             robot:localization robot:routes)
  set(script cli_cases.py)
  if(case MATCHES "^robot:")
    set(script cli_cases_robot.py)
    string(REGEX REPLACE "^robot:" "" case "${case}")
  endif()
  add_test(NAME simulator_cli.${case}
    COMMAND Python3::Interpreter "${CMAKE_CURRENT_SOURCE_DIR}/${script}"
            $<TARGET_FILE:qrecover-sim> ${case} "${CMAKE_CURRENT_BINARY_DIR}/work_${case}")
  set_tests_properties(simulator_cli.${case} PROPERTIES LABELS "simulator_cli" TIMEOUT 300)
endforeach()

# Unit tests of the learner configurations, the PI baseline and the experiment statistics.
add_executable(simulator_cli.learners test_learners.cpp)
target_link_libraries(simulator_cli.learners PRIVATE
  qrecover_catch_main qrecover_sim_model qrecover_sim_learners)
target_include_directories(simulator_cli.learners PRIVATE
  "${PROJECT_SOURCE_DIR}/examples/simulator/cli")
qrecover_set_warnings(simulator_cli.learners)
add_test(NAME simulator_cli.learners COMMAND simulator_cli.learners)
set_tests_properties(simulator_cli.learners PROPERTIES LABELS "unit;simulator_cli")

# qrecover-sim's learner flags against the table of learner fields.
find_package(CLI11 REQUIRED)
add_executable(simulator_cli.learner_flags test_learner_flags.cpp
  "${PROJECT_SOURCE_DIR}/examples/simulator/cli/options.cpp")
target_link_libraries(simulator_cli.learner_flags PRIVATE
  qrecover_catch_main qrecover_sim_model qrecover_sim_learners CLI11::CLI11 fmt::fmt)
target_include_directories(simulator_cli.learner_flags PRIVATE
  "${PROJECT_SOURCE_DIR}/examples/simulator/cli")
qrecover_set_warnings(simulator_cli.learner_flags)
add_test(NAME simulator_cli.learner_flags COMMAND simulator_cli.learner_flags)
set_tests_properties(simulator_cli.learner_flags PROPERTIES LABELS "unit;simulator_cli")
