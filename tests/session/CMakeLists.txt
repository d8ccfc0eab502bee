felis_test(session_tests session_test.cpp parameters_test.cpp result_test.cpp)
find_package(ZLIB REQUIRED)  # tests/support/png_files.hpp
target_link_libraries(session_tests PRIVATE felis_session ZLIB::ZLIB)
target_compile_definitions(session_tests PRIVATE FELIS_SESSIONS_DIR="${PROJECT_SOURCE_DIR}/sessions")

felis_test(polish_session_tests polish_session_test.cpp)
target_link_libraries(polish_session_tests PRIVATE felis_session)
target_compile_definitions(polish_session_tests PRIVATE FELIS_SESSIONS_DIR="${PROJECT_SOURCE_DIR}/sessions")
felis_test(mlsl_session_tests mlsl_session_test.cpp)
target_link_libraries(mlsl_session_tests PRIVATE felis_session)
target_compile_definitions(mlsl_session_tests PRIVATE FELIS_SESSIONS_DIR="${PROJECT_SOURCE_DIR}/sessions")
