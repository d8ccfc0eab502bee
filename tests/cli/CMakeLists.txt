# Runs the built felis binary: exit codes, messages, files written or not, resume equality.
felis_test(cli_tests cli_test.cpp)
target_link_libraries(cli_tests PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(cli_tests PRIVATE FELIS_BINARY="$<TARGET_FILE:felis>"
                                             FELIS_SESSIONS_DIR="${PROJECT_SOURCE_DIR}/sessions")
add_dependencies(cli_tests felis)
