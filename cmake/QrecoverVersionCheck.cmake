# include/qrecover/version.hpp is checked in, so that include/ alone is the whole library; it
# must say the same version as project(VERSION). Fails the configure step when it does not.
function(qrecover_check_version_header header)
  file(READ "${header}" text)
  foreach(part MAJOR MINOR PATCH)
    if(text MATCHES "#define QRECOVER_VERSION_${part} ([0-9]+)")
      set(${part} "${CMAKE_MATCH_1}")
    else()
      message(FATAL_ERROR "${header}: no `#define QRECOVER_VERSION_${part} <number>`")
    endif()
  endforeach()
  if(text MATCHES "#define QRECOVER_VERSION_STRING \"([^\"]*)\"")
    set(string "${CMAKE_MATCH_1}")
  else()
    message(FATAL_ERROR "${header}: no `#define QRECOVER_VERSION_STRING \"<version>\"`")
  endif()
  set(numbers "${MAJOR}.${MINOR}.${PATCH}")
  if(NOT numbers STREQUAL PROJECT_VERSION OR NOT string STREQUAL PROJECT_VERSION)
    message(FATAL_ERROR
      "version mismatch: ${header} says ${numbers} (QRECOVER_VERSION_STRING \"${string}\") but "
      "project(VERSION) in ${PROJECT_SOURCE_DIR}/CMakeLists.txt says ${PROJECT_VERSION}; "
      "make them equal")
  endif()
  # Editing the header re-runs this check.
  set_property(DIRECTORY "${PROJECT_SOURCE_DIR}" APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${header}")
endfunction()
