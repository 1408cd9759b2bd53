cmake_minimum_required(VERSION 3.16)
project(qrecover_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
find_package(qrecover 0.1 CONFIG REQUIRED)

add_executable(qrecover_consumer main.cpp)
target_link_libraries(qrecover_consumer PRIVATE qrecover::qrecover)
target_compile_options(qrecover_consumer PRIVATE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Werror)
