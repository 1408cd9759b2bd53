# cmake -DROOT=<source dir> -P CheckCMake316.cmake
# The robots run Ubuntu 20.04, whose CMake is 3.16, while development uses a newer one; this
# fails when a CMake file of the project uses a command or feature that 3.16 does not have.
# A list of the likely ones, not a proof: extend it when CMake adds something tempting.
set(newer
  "cmake_language\\(" "3.18 (DEFER: 3.19)"
  "cmake_path\\(" "3.20"
  "file\\((CHMOD|REAL_PATH)" "3.19"
  "file\\((ARCHIVE_CREATE|ARCHIVE_EXTRACT|CONFIGURE)" "3.18"
  "file\\(COPY_FILE" "3.21"
  "string\\(JSON" "3.19"
  "PROJECT_IS_TOP_LEVEL|[a-z]_IS_TOP_LEVEL" "3.21"
  "CMAKE_CURRENT_FUNCTION_" "3.17"
  "ZIP_LISTS" "3.17"
  "(^|[ \t])(end)?block\\(" "3.25"
  "PROPAGATE" "3.25"
  "ENVIRONMENT_MODIFICATION" "3.22"
  "FILE_SET" "3.23"
  "COMMAND_ERROR_IS_FATAL" "3.19"
  "\\$<(LINK_LANGUAGE|LINK_LIBRARY|LINK_GROUP|PATH|PATH_EQUAL|LIST):" "3.18 to 3.27"
  "CheckCompilerFlag|CheckLinkerFlag|check_compiler_flag|check_linker_flag" "3.18/3.19"
  "message\\(CHECK_" "3.17"
  "cxx_std_2[36]" "3.20"
  "-E (rm|cat) " "3.17/3.18"
  "--test-dir" "3.20 (ctest)"
  "--fresh" "3.24")

file(GLOB_RECURSE files RELATIVE "${ROOT}" "${ROOT}/*CMakeLists.txt" "${ROOT}/*.cmake"
     "${ROOT}/*.cmake.in")
set(found "")
set(count 0)
foreach(file IN LISTS files)
  # Build trees and this file (which names every pattern) are not the project's CMake code.
  if(file MATCHES "^build" OR file MATCHES "(^|/)CheckCMake316\\.cmake$")
    continue()
  endif()
  math(EXPR count "${count} + 1")
  file(STRINGS "${ROOT}/${file}" lines)
  set(number 0)
  foreach(line IN LISTS lines)
    math(EXPR number "${number} + 1")
    if(line MATCHES "^[ \t]*#")
      continue()
    endif()
    set(i 0)
    list(LENGTH newer n)
    while(i LESS n)
      list(GET newer ${i} pattern)
      math(EXPR j "${i} + 1")
      list(GET newer ${j} since)
      if(line MATCHES "${pattern}")
        string(APPEND found "\n  ${file}:${number}: needs CMake ${since}: ${line}")
      endif()
      math(EXPR i "${i} + 2")
    endwhile()
  endforeach()
endforeach()
if(found)
  message(FATAL_ERROR "newer than CMake 3.16 (cmake_minimum_required):${found}")
endif()
message(STATUS "${count} CMake files: nothing newer than 3.16 found")
