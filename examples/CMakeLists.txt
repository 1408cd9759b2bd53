# Each example in its own folder; the simulator and the ROS adapter add themselves here.
add_subdirectory(quickstart)
add_subdirectory(simulator)
