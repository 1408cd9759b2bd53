# What the examples share and the library does not install (header-only): the trajectory CSV of
# qrecover-sim and the ROS learner node. examples/magni_ros adds this folder itself under catkin.
add_library(qrecover_example_support INTERFACE)
add_library(qrecover::example_support ALIAS qrecover_example_support)
target_include_directories(qrecover_example_support INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(qrecover_example_support INTERFACE qrecover::qrecover)
