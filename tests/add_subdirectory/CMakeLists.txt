# A separate project that adds this source tree with add_subdirectory (as the README says a user
# may), built and run as C++17 and as C++20 with g++ and clang++ (whichever are installed): it
# includes every header with -I under strict warnings, and its own install must not install
# qrecover.
find_program(QRECOVER_GXX NAMES g++)
find_program(QRECOVER_CLANGXX NAMES clang++)
set(compilers "")
foreach(compiler_name gxx clangxx)
  string(TOUPPER "QRECOVER_${compiler_name}" found)
  if(${found})
    list(APPEND compilers ${compiler_name})
  endif()
endforeach()
foreach(compiler_name IN LISTS compilers)
  string(TOUPPER "QRECOVER_${compiler_name}" found)
  set(compiler "${${found}}")
  foreach(standard 17 20)
    set(name add_subdirectory.${compiler_name}.cxx${standard})
    add_test(NAME ${name}
      COMMAND "${CMAKE_COMMAND}"
        -DQRECOVER_SOURCE_DIR=${PROJECT_SOURCE_DIR}
        -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
        -DCONSUMER_BUILD_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-${compiler_name}-cxx${standard}
        -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/prefix-${compiler_name}-cxx${standard}
        -DCXX_STANDARD=${standard}
        -DCXX_COMPILER=${compiler}
        -P "${CMAKE_CURRENT_SOURCE_DIR}/run.cmake")
    set_tests_properties(${name} PROPERTIES LABELS "packaging" TIMEOUT 600)
  endforeach()
endforeach()
