felis_test(io_tests files_test.cpp)
target_link_libraries(io_tests PRIVATE felis_io)
