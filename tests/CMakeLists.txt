find_package(Catch2 2 REQUIRED)

# One Catch2 main, compiled once and linked into every test executable.
add_library(qrecover_catch_main STATIC support/catch_main.cpp)
target_link_libraries(qrecover_catch_main PUBLIC Catch2::Catch2 qrecover::qrecover)
target_include_directories(qrecover_catch_main PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_features(qrecover_catch_main PUBLIC cxx_std_17)

# Counting replacements of the global operator new and delete (qrecover_test/counting_allocator.hpp),
# for the executables that count heap allocations. OBJECT, not STATIC: a static library's
# member is linked only if the program names something in it, and the replacements must be
# linked whether or not a test calls the counter.
add_library(qrecover_counting_allocator OBJECT support/counting_allocator.cpp)
target_include_directories(qrecover_counting_allocator PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_features(qrecover_counting_allocator PUBLIC cxx_std_17)
qrecover_set_warnings(qrecover_counting_allocator)

# qrecover_add_test(<name> <source> [LABELS l...]) -> an executable and a ctest test <name>.
function(qrecover_add_test name source)
  cmake_parse_arguments(ARG "" "" "LABELS" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE qrecover_catch_main)
  if(TARGET qrecover_sim_model)
    target_link_libraries(${name} PRIVATE qrecover_sim_model)
  endif()
  qrecover_set_warnings(${name})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES LABELS "unit;${ARG_LABELS}")
endfunction()

file(GLOB_RECURSE QRECOVER_UNIT_TEST_SOURCES CONFIGURE_DEPENDS
     "${CMAKE_CURRENT_SOURCE_DIR}/unit/*/test_*.cpp")
foreach(source IN LISTS QRECOVER_UNIT_TEST_SOURCES)
  get_filename_component(component_dir "${source}" DIRECTORY)
  get_filename_component(component "${component_dir}" NAME)
  if(component STREQUAL "simulator" AND NOT TARGET qrecover_sim_model)
    continue()  # the simulator model is built with the examples
  endif()
  get_filename_component(stem "${source}" NAME_WE)
  string(REGEX REPLACE "^test_" "" stem "${stem}")
  qrecover_add_test(${component}.${stem} "${source}" LABELS ${component})
endforeach()

add_subdirectory(find_package)
add_subdirectory(add_subdirectory)
add_subdirectory(reliability)
add_subdirectory(compile_fail)
add_subdirectory(alloc)

# include/ alone (no build-tree header) plus Eigen and fmt compiles the umbrella header: the
# compiler is called directly, outside CMake's usage requirements.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set(umbrella_flags "")
  foreach(dependency Eigen3::Eigen fmt::fmt)
    get_target_property(dirs ${dependency} INTERFACE_INCLUDE_DIRECTORIES)
    foreach(dir IN LISTS dirs)
      # -isystem /usr/include would break libstdc++'s #include_next.
      if(dir AND NOT dir IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
        list(APPEND umbrella_flags -isystem "${dir}")
      endif()
    endforeach()
  endforeach()
  # The core header with -I include alone (no build-tree header), Eigen and fmt: it compiles
  # and sees none of <fcntl.h>, <unistd.h>, <filesystem> (file I/O is opt-in).
  add_test(NAME packaging.umbrella_is_lean
    COMMAND "${CMAKE_CXX_COMPILER}" -std=c++17 -fsyntax-only -Wall -Wextra -Wpedantic -Werror
            -I "${PROJECT_SOURCE_DIR}/include" ${umbrella_flags}
            "${CMAKE_CURRENT_SOURCE_DIR}/reliability/umbrella_is_lean.cpp")
  set_tests_properties(packaging.umbrella_is_lean PROPERTIES LABELS "packaging;reliability")
endif()

# cmake_minimum_required says 3.16 (Ubuntu 20.04 on the robots): no newer CMake features.
add_test(NAME packaging.cmake_3_16
         COMMAND "${CMAKE_COMMAND}" "-DROOT=${PROJECT_SOURCE_DIR}"
                 -P "${PROJECT_SOURCE_DIR}/cmake/CheckCMake316.cmake")
set_tests_properties(packaging.cmake_3_16 PROPERTIES LABELS "packaging")

# The Magni ROS tests (label `ros`), when the ROS packages are found (see examples/magni_ros).
include("${PROJECT_SOURCE_DIR}/examples/magni_ros/cmake/QrecoverRosOption.cmake")
if(QRECOVER_BUILD_ROS AND QRECOVER_BUILD_EXAMPLES)
  add_subdirectory(ros)
endif()

# Behaviour tests of the qrecover-sim program, when the simulator examples are built.
if(TARGET qrecover-sim)
  add_subdirectory(simulator_cli)
endif()
