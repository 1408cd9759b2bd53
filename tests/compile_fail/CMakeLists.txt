# Compile-fail tests: a robot type that does not fit RobotIO must be rejected with a message
# naming the missing member. Each source is an OBJECT library left out of "all"; its test builds it
# and passes only when the build output contains the expected message.
function(qrecover_add_compile_fail_test name source expected_regex)
  add_library(${name} OBJECT EXCLUDE_FROM_ALL ${source})
  target_link_libraries(${name} PRIVATE qrecover::qrecover)
  add_test(NAME compile_fail.${name}
           COMMAND "${CMAKE_COMMAND}" --build "${PROJECT_BINARY_DIR}" --target ${name})
  set_tests_properties(compile_fail.${name} PROPERTIES
    LABELS "compile_fail" PASS_REGULAR_EXPRESSION "${expected_regex}")
endfunction()

qrecover_add_compile_fail_test(robot_missing_wait_for_tick missing_wait_for_tick.cpp
  "RobotIO: the robot type needs `bool wait_for_tick\\(\\)`")
qrecover_add_compile_fail_test(robot_wrong_pose_type wrong_pose_type.cpp
  "RobotIO: the robot type needs `std::optional<qrecover::Pose2D> pose\\(\\)`")
