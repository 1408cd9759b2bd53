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

# The strictest consumer: every installed header, included with -I (not SYSTEM, as
# add_subdirectory and FetchContent give them), under the warnings a strict project sets.
file(GLOB_RECURSE headers RELATIVE "${QRECOVER_SOURCE_DIR}/include"
     "${QRECOVER_SOURCE_DIR}/include/qrecover/*.hpp")
list(SORT headers)
set(includes "")
foreach(header IN LISTS headers)
  string(APPEND includes "#include <${header}>\n")
endforeach()
file(WRITE "${PROJECT_BINARY_DIR}/every_header.hpp" "#pragma once\n${includes}")
get_target_property(system qrecover SYSTEM)
if(system)
  message(FATAL_ERROR "qrecover's headers come in as SYSTEM: the strict warnings would not see them")
endif()

add_executable(qrecover_subdir_consumer main.cpp)
target_include_directories(qrecover_subdir_consumer PRIVATE "${PROJECT_BINARY_DIR}")
target_link_libraries(qrecover_subdir_consumer PRIVATE qrecover::qrecover)
target_compile_options(qrecover_subdir_consumer PRIVATE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Werror)
install(TARGETS qrecover_subdir_consumer RUNTIME DESTINATION bin)
