# qrecover-sim: the command-line program (train, experiment, inspect).
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

add_executable(qrecover-sim
  main.cpp
  options.cpp
  train_command.cpp
  experiment.cpp
  experiment_report.cpp
  experiment_command.cpp
  inspect_command.cpp)
target_link_libraries(qrecover-sim PRIVATE
  qrecover_sim_model qrecover_sim_learners qrecover::example_support CLI11::CLI11 nlohmann_json::nlohmann_json
  fmt::fmt Threads::Threads)
target_compile_features(qrecover-sim PRIVATE cxx_std_17)
qrecover_set_warnings(qrecover-sim)
