# Script for the add_subdirectory tests (see CMakeLists.txt next to it): configure, build and
# run the consumer, install it, and check that the install holds the consumer and no qrecover.
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    list(JOIN ARGN " " command)
    message(FATAL_ERROR "failed (${rc}): ${command}")
  endif()
endfunction()

file(REMOVE_RECURSE "${PREFIX}" "${CONSUMER_BUILD_DIR}")
run("${CMAKE_COMMAND}" -S "${CONSUMER_SOURCE_DIR}" -B "${CONSUMER_BUILD_DIR}"
    "-DQRECOVER_SOURCE_DIR=${QRECOVER_SOURCE_DIR}" "-DCMAKE_CXX_STANDARD=${CXX_STANDARD}"
    "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}" "-DCMAKE_BUILD_TYPE=Release")
run("${CMAKE_COMMAND}" --build "${CONSUMER_BUILD_DIR}")
run("${CONSUMER_BUILD_DIR}/qrecover_subdir_consumer")
run("${CMAKE_COMMAND}" --install "${CONSUMER_BUILD_DIR}" --prefix "${PREFIX}")

file(GLOB_RECURSE installed RELATIVE "${PREFIX}" "${PREFIX}/*")
if(NOT installed MATCHES "(^|;)bin/qrecover_subdir_consumer(;|$)")
  message(FATAL_ERROR "the consumer's install did not install its own program; it installed: "
                      "${installed}")
endif()
list(FILTER installed INCLUDE REGEX "(^|/)qrecover/")
if(installed)
  message(FATAL_ERROR "the consumer's install also installed qrecover: ${installed}")
endif()
