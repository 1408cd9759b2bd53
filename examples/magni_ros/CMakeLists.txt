# The Magni on ROS 1: MagniRobotIO, the learner node, the fake Magni node.
#
# Two ways in:
#  - catkin_make in a workspace holding this repository: this folder is the catkin package
#    qrecover_magni (catkin defines CATKIN_DEVEL_PREFIX before anything else);
#  - qrecover's own CMake build (examples/), with the ROS packages from pkg-config, when
#    QRECOVER_BUILD_ROS is ON.
cmake_minimum_required(VERSION 3.16)

set(QRECOVER_MAGNI_ROOT "${CMAKE_CURRENT_LIST_DIR}/../..")

if(DEFINED CATKIN_DEVEL_PREFIX)
  project(qrecover_magni VERSION 0.1.0 LANGUAGES CXX)
  set(QRECOVER_MAGNI_CATKIN ON)
  find_package(catkin REQUIRED COMPONENTS
    roscpp rosgraph_msgs geometry_msgs nav_msgs std_msgs std_srvs tf2_ros tf2_geometry_msgs
    visualization_msgs)
  catkin_package()
  # The header-only core of this repository, without its tests, examples or install rules.
  set(QRECOVER_BUILD_TESTS OFF CACHE BOOL "" FORCE)
  set(QRECOVER_BUILD_EXAMPLES OFF CACHE BOOL "" FORCE)
  set(QRECOVER_BUILD_BENCHMARKS OFF CACHE BOOL "" FORCE)
  set(QRECOVER_INSTALL OFF CACHE BOOL "" FORCE)
  add_subdirectory("${QRECOVER_MAGNI_ROOT}" qrecover EXCLUDE_FROM_ALL)
  add_library(qrecover_magni_ros INTERFACE)
  target_include_directories(qrecover_magni_ros SYSTEM INTERFACE ${catkin_INCLUDE_DIRS})
  target_link_libraries(qrecover_magni_ros INTERFACE ${catkin_LIBRARIES})
else()
  include("${CMAKE_CURRENT_LIST_DIR}/cmake/QrecoverRosOption.cmake")
  if(NOT QRECOVER_BUILD_ROS)
    return()
  endif()
  set(QRECOVER_MAGNI_CATKIN OFF)
  add_library(qrecover_magni_ros INTERFACE)
  target_link_libraries(qrecover_magni_ros INTERFACE PkgConfig::QRECOVER_ROS)
endif()

if(NOT COMMAND qrecover_set_warnings)
  include("${QRECOVER_MAGNI_ROOT}/cmake/QrecoverWarnings.cmake")
endif()

# Files that include ROS message headers must be C++17: Debian's generated headers do not
# compile as C++20.
function(qrecover_magni_target target)
  set_target_properties(${target} PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON
                                             CXX_EXTENSIONS OFF)
  qrecover_set_warnings(${target})
endfunction()

# The simulator's model and named learner configurations (header-only).
add_library(qrecover_magni_sim INTERFACE)
target_include_directories(qrecover_magni_sim INTERFACE
  "${QRECOVER_MAGNI_ROOT}/examples/simulator/model"
  "${QRECOVER_MAGNI_ROOT}/examples/simulator/learners")
target_link_libraries(qrecover_magni_sim INTERFACE qrecover::qrecover)

add_library(qrecover_magni_io STATIC src/magni_robot_io.cpp src/magni_tick.cpp
                                     src/magni_episode_reset.cpp src/magni_localization.cpp)
target_include_directories(qrecover_magni_io PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/include")
target_link_libraries(qrecover_magni_io PUBLIC qrecover::qrecover qrecover_magni_ros)
qrecover_magni_target(qrecover_magni_io)

add_executable(qrecover_fake_magni src/fake_magni_node.cpp)
target_link_libraries(qrecover_fake_magni PRIVATE qrecover_magni_io qrecover_magni_sim)
qrecover_magni_target(qrecover_fake_magni)

find_package(nlohmann_json 3 REQUIRED)
add_executable(qrecover_magni_node src/learner_node.cpp src/learner_params.cpp
                                   src/learner_telemetry.cpp src/path_route.cpp)
# The trajectory CSV, shared with qrecover-sim (examples/support; under catkin, added here).
if(NOT TARGET qrecover::example_support)
  add_subdirectory("${QRECOVER_MAGNI_ROOT}/examples/support" qrecover_example_support)
endif()
target_link_libraries(qrecover_magni_node PRIVATE qrecover_magni_io qrecover_magni_sim
                                                  qrecover::example_support
                                                  nlohmann_json::nlohmann_json)
qrecover_magni_target(qrecover_magni_node)

# The step test that measures the robot's command latency (the learner's ~latency_s).
add_executable(qrecover_latency_probe src/latency_probe_node.cpp)
target_link_libraries(qrecover_latency_probe PRIVATE qrecover_magni_io)
qrecover_magni_target(qrecover_latency_probe)
set(QRECOVER_MAGNI_NODES qrecover_fake_magni qrecover_magni_node qrecover_latency_probe)

if(QRECOVER_MAGNI_CATKIN)
  install(TARGETS ${QRECOVER_MAGNI_NODES}
          RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
  install(DIRECTORY launch config rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
endif()
