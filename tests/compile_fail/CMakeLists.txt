# Compile-fail tests: a component that does not fit its role must be rejected with a message
# naming what is missing. Each source is an OBJECT library left out of "all"; its test builds it
# and passes only when the build output matches one of the expected regular expressions.
function(qrecover_add_compile_fail_test name source)
  add_library(${name} OBJECT EXCLUDE_FROM_ALL ${source})
  target_link_libraries(${name} PRIVATE qrecover::qrecover)
  add_test(NAME compile_fail.${name}
           COMMAND "${CMAKE_COMMAND}" --build "${PROJECT_BINARY_DIR}" --target ${name})
  set_tests_properties(compile_fail.${name} PROPERTIES
    LABELS "compile_fail" PASS_REGULAR_EXPRESSION "${ARGN}")
endfunction()

# The same test as qrecover/concepts.hpp makes for QRECOVER_HAS_CONCEPTS.
include(CheckCXXSourceCompiles)
check_cxx_source_compiles([=[
#include <version>
#if !(defined(__cpp_concepts) && __cpp_concepts >= 201907L && defined(__cpp_lib_concepts))
#error "no concepts"
#endif
int main() { return 0; }
]=] QRECOVER_COMPILE_FAIL_CONCEPTS)

# GCC quotes with ‘’ (several bytes) or '' depending on the locale: quotes match [^A-Za-z]*.
if(QRECOVER_COMPILE_FAIL_CONCEPTS)
  # C++20: the templates are constrained, so the compiler names the concept and the expression.
  qrecover_add_compile_fail_test(robot_missing_wait_for_tick_concept missing_wait_for_tick.cpp
    "satisfaction of [^A-Za-z]*RobotIO<[A-Za-z]+>.*required expression [^A-Za-z]*robot\\.wait_for_tick\\(\\)[^A-Za-z]* is invalid")
  qrecover_add_compile_fail_test(robot_wrong_pose_type_concept wrong_pose_type.cpp
    "satisfaction of [^A-Za-z]*RobotIO<[A-Za-z]+>.*[^A-Za-z]robot\\.pose\\(\\)[^A-Za-z]* does not satisfy return-type-requirement")
  # Trainer is constrained by Explorer: the concept is named, not a missing member deep inside.
  qrecover_add_compile_fail_test(explorer_without_begin_episode_concept
    explorer_without_begin_episode.cpp
    "satisfaction of [^A-Za-z]*Explorer<.*required expression [^A-Za-z]*explorer\\.begin_episode\\(n\\)[^A-Za-z]* is invalid")
  qrecover_add_compile_fail_test(explorer_choose_not_const_concept explorer_choose_not_const.cpp
    "satisfaction of [^A-Za-z]*Explorer<.*required expression [^A-Za-z]*const_explorer\\.choose\\(t, n, rng\\)[^A-Za-z]* is invalid")
  # run_session is constrained by RobotIO: the call is refused, naming the missing member.
  qrecover_add_compile_fail_test(robot_without_begin_episode_concept
    robot_without_begin_episode.cpp
    "satisfaction of [^A-Za-z]*RobotIO<.*required expression [^A-Za-z]*robot\\.begin_episode\\(start\\)[^A-Za-z]* is invalid")
  # FusedRobot is constrained by PoseFixSource.
  qrecover_add_compile_fail_test(fix_source_without_restart_concept fix_source_without_restart.cpp
    "satisfaction of [^A-Za-z]*PoseFixSource<.*required expression [^A-Za-z]*source\\.restart\\(\\)[^A-Za-z]* is invalid")
else()
  # C++17: check_robot_io<R>() names the missing member in words.
  qrecover_add_compile_fail_test(robot_missing_wait_for_tick missing_wait_for_tick.cpp
    "RobotIO: the robot type needs `bool wait_for_tick\\(\\)`")
  qrecover_add_compile_fail_test(robot_wrong_pose_type wrong_pose_type.cpp
    "RobotIO: the robot type needs `std::optional<qrecover::Pose2D> pose\\(\\)`")
  # C++17: check_explorer<E, Table, G>() likewise.
  qrecover_add_compile_fail_test(explorer_without_begin_episode explorer_without_begin_episode.cpp
    "Explorer: the explorer type needs `void begin_episode\\(std::size_t\\)`")
  qrecover_add_compile_fail_test(explorer_choose_not_const explorer_choose_not_const.cpp
    "Explorer: choose\\(table, state, rng\\) must be a const member function")
  qrecover_add_compile_fail_test(robot_without_begin_episode robot_without_begin_episode.cpp
    "RobotIO: the robot type needs `bool begin_episode\\(const qrecover::EpisodeStart&\\)`")
  qrecover_add_compile_fail_test(fix_source_without_restart fix_source_without_restart.cpp
    "PoseFixSource: the source type needs `void restart\\(\\)`")
endif()
