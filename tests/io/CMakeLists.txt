felis_test(io_tests files_test.cpp png_text_test.cpp)
find_package(ZLIB REQUIRED)
target_link_libraries(io_tests PRIVATE felis_io felis_png_text ZLIB::ZLIB)
