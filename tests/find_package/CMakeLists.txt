# Installs qrecover into a temporary prefix, then configures and builds a separate consumer
# project against it with find_package(qrecover CONFIG REQUIRED), as C++17 and as C++20.
set(prefix "${CMAKE_CURRENT_BINARY_DIR}/prefix")
foreach(standard 17 20)
  add_test(NAME find_package.cxx${standard}
    COMMAND "${CMAKE_COMMAND}"
      -DQRECOVER_SOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DQRECOVER_BUILD_DIR=${PROJECT_BINARY_DIR}
      -DPREFIX=${prefix}
      -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
      -DCONSUMER_BUILD_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-cxx${standard}
      -DCXX_STANDARD=${standard}
      -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
      -P "${CMAKE_CURRENT_SOURCE_DIR}/run.cmake")
  set_tests_properties(find_package.cxx${standard} PROPERTIES
    LABELS "packaging" RESOURCE_LOCK qrecover_install_prefix)
endforeach()
