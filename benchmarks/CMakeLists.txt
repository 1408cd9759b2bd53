# qrecover-benchmarks: Google Benchmark (Debian's libbenchmark-dev) microbenchmarks of the
# learning step, hand-written versus through qrecover. Run them with benchmarks/run.sh.
find_package(benchmark REQUIRED)

add_executable(qrecover-benchmarks
  main.cpp
  bench_step.cpp
  bench_components.cpp
  bench_simulator.cpp)
target_link_libraries(qrecover-benchmarks PRIVATE qrecover::qrecover benchmark::benchmark)
target_compile_features(qrecover-benchmarks PRIVATE cxx_std_17)
qrecover_set_warnings(qrecover-benchmarks)

# The seed step in a plain loop, for counting its instructions with callgrind
# (benchmarks/count_instructions.sh).
add_executable(qrecover-step-loop step_loop.cpp)
target_link_libraries(qrecover-step-loop PRIVATE qrecover::qrecover)
target_compile_features(qrecover-step-loop PRIVATE cxx_std_17)
qrecover_set_warnings(qrecover-step-loop)

# The simulator benchmarks need the simulator model (built with the examples).
if(TARGET qrecover_sim_model)
  target_link_libraries(qrecover-benchmarks PRIVATE qrecover_sim_model)
  target_compile_definitions(qrecover-benchmarks PRIVATE QRECOVER_BENCH_SIMULATOR)
endif()
