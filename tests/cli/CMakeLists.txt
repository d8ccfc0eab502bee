# Runs the built felis binary: exit codes, messages, files written or not, resume equality.
felis_test(cli_tests cli_test.cpp)
# felis_png_text reads the session a PNG carries (issue 12); the PNG tests need the UI's commands.
target_link_libraries(cli_tests PRIVATE nlohmann_json::nlohmann_json felis_io felis_png_text)
target_compile_definitions(cli_tests PRIVATE FELIS_BINARY="$<TARGET_FILE:felis>"
                                             FELIS_SESSIONS_DIR="${PROJECT_SOURCE_DIR}/sessions"
                                             FELIS_HAS_UI=$<BOOL:${FELIS_BUILD_UI}>)
add_dependencies(cli_tests felis)
