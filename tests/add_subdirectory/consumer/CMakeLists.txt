cmake_minimum_required(VERSION 3.16)
project(qrecover_subdir_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
add_subdirectory("${QRECOVER_SOURCE_DIR}" qrecover)

# Not the top-level project: qrecover's tests, examples and benchmarks stay out.
foreach(target qrecover_catch_main qrecover_sim_model qrecover-quickstart qrecover-benchmarks)
  if(TARGET ${target})
    message(FATAL_ERROR "add_subdirectory(qrecover) defined ${target}")
  endif()
endforeach()

add_executable(qrecover_subdir_consumer main.cpp)
target_link_libraries(qrecover_subdir_consumer PRIVATE qrecover::qrecover)
target_compile_options(qrecover_subdir_consumer PRIVATE -Wall -Wextra -Wpedantic -Werror)
install(TARGETS qrecover_subdir_consumer RUNTIME DESTINATION bin)
