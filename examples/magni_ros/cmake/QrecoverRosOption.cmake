# Finds the ROS 1 packages the Magni example needs (pkg-config, as Debian ships them) and
# defines QRECOVER_BUILD_ROS, ON when they are all found. Safe to include more than once.
include_guard(GLOBAL)

set(QRECOVER_ROS_PACKAGES
    roscpp rosgraph_msgs geometry_msgs nav_msgs std_msgs std_srvs tf2_ros tf2_geometry_msgs
    visualization_msgs)

find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(QRECOVER_ROS QUIET IMPORTED_TARGET GLOBAL ${QRECOVER_ROS_PACKAGES})
endif()
if(NOT QRECOVER_ROS_FOUND)
  set(QRECOVER_ROS_FOUND OFF)
endif()

option(QRECOVER_BUILD_ROS "Build the Magni ROS 1 nodes and their tests (needs roscpp)"
       ${QRECOVER_ROS_FOUND})
if(QRECOVER_BUILD_ROS AND NOT QRECOVER_ROS_FOUND)
  message(FATAL_ERROR "QRECOVER_BUILD_ROS is ON but pkg-config did not find all of: "
                      "${QRECOVER_ROS_PACKAGES} (on Debian 12: see .ci/packages)")
endif()
