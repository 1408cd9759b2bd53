# The differential-drive simulator model with damage models (header-only), used by the
# qrecover-sim CLI, the ROS fake Magni node, the benchmarks and the tests.
add_library(qrecover_sim_model INTERFACE)
add_library(qrecover::sim_model ALIAS qrecover_sim_model)
target_include_directories(qrecover_sim_model INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}/model")
target_link_libraries(qrecover_sim_model INTERFACE qrecover::qrecover)

# Programs built on the model (CLI, experiment runner) follow.
add_subdirectory(learners)
add_subdirectory(cli)
