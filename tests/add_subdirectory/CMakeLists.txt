# A separate project that adds this source tree with add_subdirectory (as the README says a user
# may), built and run as C++17 and as C++20; its own install must not install qrecover.
foreach(standard 17 20)
  add_test(NAME add_subdirectory.cxx${standard}
    COMMAND "${CMAKE_COMMAND}"
      -DQRECOVER_SOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
      -DCONSUMER_BUILD_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-cxx${standard}
      -DPREFIX=${CMAKE_CURRENT_BINARY_DIR}/prefix-cxx${standard}
      -DCXX_STANDARD=${standard}
      -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
      -P "${CMAKE_CURRENT_SOURCE_DIR}/run.cmake")
  set_tests_properties(add_subdirectory.cxx${standard} PROPERTIES LABELS "packaging" TIMEOUT 600)
endforeach()
