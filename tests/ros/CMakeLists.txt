# End-to-end tests over a real rosmaster (label `ros`). Each test case runs alone in its own
# process inside a private network namespace (run_in_netns.sh): its own master on a free
# loopback port, ROS_HOME and ROS_LOG_DIR in a temporary folder, every process stopped by PID.

find_program(QRECOVER_UNSHARE unshare)
find_program(QRECOVER_IP ip)
find_program(QRECOVER_ROSMASTER rosmaster)
if(NOT QRECOVER_UNSHARE OR NOT QRECOVER_IP OR NOT QRECOVER_ROSMASTER)
  message(FATAL_ERROR "the ROS tests need unshare (util-linux), ip (iproute2) and rosmaster "
                      "(python3-rosmaster); see .ci/packages")
endif()

set(QRECOVER_NETNS "${CMAKE_CURRENT_SOURCE_DIR}/run_in_netns.sh")

# qrecover_ros_test(<exe> <source>... CASES "name"... [TIMEOUT s] [LABELS l...])
function(qrecover_ros_test exe)
  cmake_parse_arguments(ARG "" "TIMEOUT" "CASES;LABELS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 60)
  endif()
  add_executable(${exe} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${exe} PRIVATE qrecover_catch_main qrecover_magni_io)
  target_include_directories(${exe} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/support")
  set_target_properties(${exe} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                                          CXX_EXTENSIONS OFF)
  qrecover_set_warnings(${exe})
  # For the cases that run a launch file (nodes_world.hpp's roslaunch).
  target_compile_definitions(${exe} PRIVATE
    QRECOVER_MAGNI_PACKAGE_DIR="${PROJECT_SOURCE_DIR}/examples/magni_ros"
    QRECOVER_MAGNI_BIN_DIR="$<TARGET_FILE_DIR:qrecover_magni_node>")
  foreach(case IN LISTS ARG_CASES)
    string(REGEX REPLACE "^[^:]*: " "" short "${case}")
    string(REGEX REPLACE "[^A-Za-z0-9]+" "_" short "${short}")
    string(REGEX REPLACE "_$" "" short "${short}")
    set(name "ros.${exe}.${short}")
    string(REGEX REPLACE "^ros\\.test_" "ros." name "${name}")
    add_test(NAME ${name} COMMAND "${QRECOVER_NETNS}" $<TARGET_FILE:${exe}> --warn NoTests "${case}")
    set_tests_properties(${name} PROPERTIES
      LABELS "ros;${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT}
      ENVIRONMENT "PATH=$<TARGET_FILE_DIR:qrecover_fake_magni>:$ENV{PATH}"
      RUN_SERIAL ON)
  endforeach()
endfunction()

qrecover_ros_test(test_magni_io test_magni_io.cpp CASES
  "magni_io: commands are shaped and a stale pose gives zero velocity within 0.5 s"
  "magni_io: a non-finite pose is no pose and gives zero velocity"
  "magni_io: tf is preferred and /odom is the fallback"
  "magni_io: ticks follow sim time and a stopped clock does not freeze the wait"
  "magni_io: a stop request ends the wait and leaves zero velocity")

# One executable, its cases in a file per concern (the names stay ros.nodes.*).
qrecover_ros_test(test_nodes test_nodes_learning.cpp test_nodes_driving.cpp
  test_nodes_refusals.cpp test_nodes_latency_probe.cpp test_nodes_routes.cpp
  test_nodes_localization.cpp TIMEOUT 400 CASES
  "nodes: the learner learns against a biased fake Magni and a restarted one resumes"
  "nodes: best told 0.2 s of latency by a fake Magni with none warns that its lane fitted another and names latency_s"
  "nodes: when the fake Magni dies /cmd_vel reads zero within 0.5 s and the aborted episode's updates are kept"
  "nodes: SIGINT to the learner leaves a zero /cmd_vel as the last command"
  "nodes: shuttle and operator resets start each episode on a line"
  "nodes: a damaged table is refused untouched until force_new keeps it as a backup"
  "nodes: with /use_sim_time and no /clock a fresh pose still gives zero /cmd_vel"
  "nodes: a /clock frozen mid-episode with a fresh pose gives zero /cmd_vel within 0.5 s"
  "nodes: unwritable outputs stop the learner before the robot moves"
  "nodes: a trajectory_csv that is the table's file is refused naming both parameters"
  "nodes: a trajectory_csv that is a device or a FIFO is refused and stays one"
  "nodes: parameters are read as given (whole numbers and lists) and resuming notes what differs or refuses another speed naming what to set"
  "nodes: one driver per robot (another cmd_vel publisher or the same name ends the run)"
  "nodes: magni_learn.launch twice leaves the base a zero (the first replaced and the second refused by its table)"
  "nodes: a pose that jumps mid-episode stops the learner naming the jump"
  "nodes: an odometry restarted during the shuttle's turn stops the learner naming it"
  "nodes: the latency probe reports the fake Magni's latency_s 0.1 and 0.2 within 25 ms and its angular acceleration within 20 %"
  "nodes: at 20 Hz odometry with turn and pose noise the latency probe's defaults find 0.06 and 0.14 s within 15 ms and the angular limit within 15 % in 5 of 5 runs"
  "nodes: the latency probe moves only with floor_is_clear and stops on SIGINT"
  "nodes: best as the default learns against a fake Magni with latency and noise and a motor ratio within 10 training episodes"
  "nodes: the learner fields qrecover-sim sets are parameters and are checked naming them"
  "nodes: the fake Magni's damage change is refused without its trigger or its damage and its localizer without its rate or in its odometry's frame"
  "nodes: best re-adapts when the fake Magni's bias changes sign (a detection after the change and a pass again within 6 training episodes)"
  "nodes: best learns the rounded square reset-free against a fake Magni with latency and noise and a motor ratio and shows the route"
  "nodes: a nav_msgs/Path published by another node is followed and one in another frame is refused naming it"
  "nodes: route parameters that name no route or do not go together are refused naming the parameter"
  "nodes: in the map frame against a fake Magni with a flat tyre and a 5 Hz correction best learns the true line on true_odom"
  "nodes: when the map frame stops the robot stops and the learner names the correction"
  "nodes: in the map frame best learns the rounded square reset-free against a fake Magni with a flat tyre and keeps the truth near the route")
# The nodes under test, found on PATH by the tests.
add_dependencies(test_nodes qrecover_fake_magni qrecover_magni_node qrecover_latency_probe)
# The latency probe's measurements against fake Magnis: timing, which a sanitizer build (several
# times slower) would measure instead; .ci/run leaves the label `timing` out of that build.
set_property(TEST
  "ros.nodes.the_latency_probe_reports_the_fake_Magni_s_latency_s_0_1_and_0_2_within_25_ms_and_its_angular_acceleration_within_20"
  "ros.nodes.at_20_Hz_odometry_with_turn_and_pose_noise_the_latency_probe_s_defaults_find_0_06_and_0_14_s_within_15_ms_and_the_angular_limit_within_15_in_5_of_5_runs"
  APPEND PROPERTY LABELS timing)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(test_nodes PRIVATE nlohmann_json::nlohmann_json)

# When the learner writes its table (io::LearnerStore): every episode in train mode, never in
# evaluate mode.
qrecover_ros_test(test_table_saves test_table_saves.cpp TIMEOUT 400 CASES
  "table: train mode saves after every episode (evaluations too) and evaluate mode never")
add_dependencies(test_table_saves qrecover_fake_magni qrecover_magni_node)

# catkin_make builds the package in a workspace, as on the robot (slow: label `catkin` too).
find_program(QRECOVER_CATKIN_MAKE catkin_make)
if(QRECOVER_CATKIN_MAKE)
  add_test(NAME ros.catkin_make
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/catkin_make_test.sh" "${PROJECT_SOURCE_DIR}")
  set_tests_properties(ros.catkin_make PROPERTIES LABELS "ros;catkin;packaging" TIMEOUT 1800 RUN_SERIAL ON)
endif()

# The command shaping needs no master: an ordinary unit test, built with the ROS example.
add_executable(test_command_shaping test_command_shaping.cpp)
target_link_libraries(test_command_shaping PRIVATE qrecover_catch_main qrecover::qrecover)
target_include_directories(test_command_shaping PRIVATE
  "${PROJECT_SOURCE_DIR}/examples/magni_ros/include")
qrecover_set_warnings(test_command_shaping)
add_test(NAME ros.command_shaping COMMAND test_command_shaping)
set_tests_properties(ros.command_shaping PROPERTIES LABELS "ros;unit")

# The latency probe's timing and statistics, against a synthetic odometry (no master).
add_executable(test_latency_probe test_latency_probe.cpp)
target_link_libraries(test_latency_probe PRIVATE qrecover_catch_main qrecover::qrecover)
target_include_directories(test_latency_probe PRIVATE
  "${PROJECT_SOURCE_DIR}/examples/magni_ros/include")
qrecover_set_warnings(test_latency_probe)
add_test(NAME ros.latency_probe_timing COMMAND test_latency_probe)
set_tests_properties(ros.latency_probe_timing PROPERTIES LABELS "ros;unit")

# sim_learn.launch under roslaunch (python3-roslaunch), end to end; and every node parameter an
# argument of both launch files (roslaunch --dump-params: nothing runs, no master).
find_program(QRECOVER_ROSLAUNCH roslaunch)
if(QRECOVER_ROSLAUNCH)
  # The learner's parameters read through the table of learner fields, for the test below.
  add_executable(qrecover_learner_params learner_params.cpp)
  target_link_libraries(qrecover_learner_params PRIVATE qrecover::qrecover)
  qrecover_set_warnings(qrecover_learner_params)
  # The fake Magni's, read through the table of scenario fields.
  add_executable(qrecover_scenario_params scenario_params.cpp)
  target_link_libraries(qrecover_scenario_params PRIVATE qrecover_magni_sim)
  qrecover_set_warnings(qrecover_scenario_params)
  # The launch files' blocks of learner fields, rewritten from the table (launch_fields.py).
  add_custom_target(qrecover_launch_fields
    COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/launch_fields.py" write
            "${PROJECT_SOURCE_DIR}/examples/magni_ros" $<TARGET_FILE:qrecover_learner_params>
    DEPENDS qrecover_learner_params
    COMMENT "Writing the learner fields of the launch files from the table of learner fields")
  add_test(NAME ros.launch_arguments
           COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/launch_args_test.py"
                   "${PROJECT_SOURCE_DIR}/examples/magni_ros"
                   $<TARGET_FILE:qrecover_learner_params>
                   $<TARGET_FILE:qrecover_scenario_params>)
  set_tests_properties(ros.launch_arguments PROPERTIES LABELS "ros" TIMEOUT 120)
  add_test(NAME ros.sim_learn_launch
           COMMAND "${QRECOVER_NETNS}" "${CMAKE_CURRENT_SOURCE_DIR}/launch_test.sh"
                   "${PROJECT_SOURCE_DIR}/examples/magni_ros"
                   $<TARGET_FILE_DIR:qrecover_magni_node>)
  set_tests_properties(ros.sim_learn_launch PROPERTIES LABELS "ros" TIMEOUT 240 RUN_SERIAL ON)
endif()

# The long learning runs against the fake Magni (label `long_learning`, 2.4 min of the sanitizer
# pass): .ci/run's sanitizer pass leaves them out. The node code they drive runs there in the
# shorter cases (a learning run and its resume, the table's saves, the map frame, the refusals),
# and the library's learning in the unit and simulator tests.
get_directory_property(qrecover_ros_tests TESTS)
foreach(test IN LISTS qrecover_ros_tests)
  if(test MATCHES "re_adapts|rounded_square_reset_free|best_as_the_default_learns|nav_msgs_Path_published|sim_learn_launch")
    set_property(TEST ${test} APPEND PROPERTY LABELS long_learning)
  endif()
endforeach()
