cmake_minimum_required(VERSION 3.16)

project(qrecover
  VERSION 0.1.0
  DESCRIPTION "Tabular Q-learning with which a damaged mobile robot learns to drive its path"
  HOMEPAGE_URL "https://github.com/qrecover/qrecover"
  LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(QRECOVER_IS_TOP_LEVEL ON)
else()
  set(QRECOVER_IS_TOP_LEVEL OFF)
endif()

option(QRECOVER_BUILD_TESTS "Build qrecover's tests" ${QRECOVER_IS_TOP_LEVEL})
option(QRECOVER_BUILD_EXAMPLES "Build the simulator and robot examples" ${QRECOVER_IS_TOP_LEVEL})
option(QRECOVER_BUILD_BENCHMARKS "Build the Google Benchmark microbenchmarks" ${QRECOVER_IS_TOP_LEVEL})
# Off under add_subdirectory: a parent project's install must not install qrecover too.
option(QRECOVER_INSTALL "Generate qrecover's install rules" ${QRECOVER_IS_TOP_LEVEL})
option(QRECOVER_WERROR "Treat warnings in qrecover's own code as errors" OFF)
option(QRECOVER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(QRECOVER_IS_TOP_LEVEL)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
endif()

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(QrecoverWarnings)
include(QrecoverSanitizers)
include(QrecoverVersionCheck)
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)

qrecover_check_version_header("${PROJECT_SOURCE_DIR}/include/qrecover/version.hpp")

add_library(qrecover INTERFACE)
add_library(qrecover::qrecover ALIAS qrecover)
target_compile_features(qrecover INTERFACE cxx_std_17)
target_include_directories(qrecover INTERFACE
  "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
target_link_libraries(qrecover INTERFACE Eigen3::Eigen fmt::fmt)

if(QRECOVER_INSTALL)
  include(CMakePackageConfigHelpers)
  # Header-only, so architecture-independent: share/, not lib/.
  set(QRECOVER_CMAKE_DIR "${CMAKE_INSTALL_DATADIR}/cmake/qrecover")
  install(TARGETS qrecover EXPORT qrecoverTargets)
  install(DIRECTORY include/qrecover DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
  install(EXPORT qrecoverTargets NAMESPACE qrecover:: DESTINATION "${QRECOVER_CMAKE_DIR}")
  configure_package_config_file(cmake/qrecoverConfig.cmake.in
    "${PROJECT_BINARY_DIR}/qrecoverConfig.cmake"
    INSTALL_DESTINATION "${QRECOVER_CMAKE_DIR}")
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/qrecoverConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES "${PROJECT_BINARY_DIR}/qrecoverConfig.cmake"
                "${PROJECT_BINARY_DIR}/qrecoverConfigVersion.cmake"
          DESTINATION "${QRECOVER_CMAKE_DIR}")
  install(FILES LICENSE DESTINATION "${CMAKE_INSTALL_DATADIR}/doc/qrecover")
endif()

# examples first: tests link the simulator model when it is built.
if(QRECOVER_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(QRECOVER_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(QRECOVER_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
