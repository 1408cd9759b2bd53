# Each example in its own folder; the simulator and the ROS adapter add themselves here.
add_subdirectory(support)  # what the simulator and the ROS node share, not installed
add_subdirectory(quickstart)
add_subdirectory(simulator)
add_subdirectory(magni_ros)  # ROS 1 Magni nodes; skips itself unless QRECOVER_BUILD_ROS
