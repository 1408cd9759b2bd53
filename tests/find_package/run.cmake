# Script for the find_package tests (see CMakeLists.txt next to it).
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    list(JOIN ARGN " " command)
    message(FATAL_ERROR "failed (${rc}): ${command}")
  endif()
endfunction()

file(REMOVE_RECURSE "${PREFIX}" "${CONSUMER_BUILD_DIR}")
run("${CMAKE_COMMAND}" --install "${QRECOVER_BUILD_DIR}" --prefix "${PREFIX}")
run("${CMAKE_COMMAND}" -S "${CONSUMER_SOURCE_DIR}" -B "${CONSUMER_BUILD_DIR}"
    "-DCMAKE_PREFIX_PATH=${PREFIX}" "-DCMAKE_CXX_STANDARD=${CXX_STANDARD}"
    "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
run("${CMAKE_COMMAND}" --build "${CONSUMER_BUILD_DIR}")
run("${CONSUMER_BUILD_DIR}/qrecover_consumer")

# Header-only, so the package files are architecture-independent: under share/, none under lib/.
if(NOT EXISTS "${PREFIX}/share/cmake/qrecover/qrecoverConfig.cmake" OR EXISTS "${PREFIX}/lib")
  message(FATAL_ERROR "the package files are not under ${PREFIX}/share/cmake/qrecover alone")
endif()

# Only the library is installed: what the examples share (examples/support) stays in the tree.
file(GLOB_RECURSE installed RELATIVE "${PREFIX}" "${PREFIX}/*")
file(GLOB_RECURSE example_support RELATIVE "${QRECOVER_SOURCE_DIR}/examples/support"
     "${QRECOVER_SOURCE_DIR}/examples/support/*.hpp")
foreach(header IN LISTS example_support)
  get_filename_component(name "${header}" NAME)
  foreach(file IN LISTS installed)
    get_filename_component(installed_name "${file}" NAME)
    if(installed_name STREQUAL name)
      message(FATAL_ERROR "${file} is installed: it is the examples' (examples/support/${header})")
    endif()
  endforeach()
endforeach()
if(NOT example_support)
  message(FATAL_ERROR "no header found under ${QRECOVER_SOURCE_DIR}/examples/support")
endif()
