add_executable(qrecover-quickstart main.cpp)
target_link_libraries(qrecover-quickstart PRIVATE qrecover::qrecover)
qrecover_set_warnings(qrecover-quickstart)
