# The PI baseline (header-only), shared by
# qrecover-sim, the ROS node and the tests.
add_library(qrecover_sim_learners INTERFACE)
target_include_directories(qrecover_sim_learners INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(qrecover_sim_learners INTERFACE qrecover::qrecover)
