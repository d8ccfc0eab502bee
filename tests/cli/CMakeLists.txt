# Runs the built felis binary: exit codes, messages, files written or not, resume equality.
felis_test(cli_tests cli_test.cpp)
# felis_png_text reads the session a PNG carries (issue 12); the PNG tests need the UI's commands.
target_link_libraries(cli_tests PRIVATE nlohmann_json::nlohmann_json felis_io felis_png_text)
target_compile_definitions(cli_tests PRIVATE FELIS_BINARY="$<TARGET_FILE:felis>"
                                             FELIS_SESSIONS_DIR="${PROJECT_SOURCE_DIR}/sessions"
                                             FELIS_VERSIONS_DIR="${PROJECT_SOURCE_DIR}/tests/reliability/versions"
                                             FELIS_HAS_UI=$<BOOL:${FELIS_BUILD_UI}>)
add_dependencies(cli_tests felis)

# What the commands that draw nothing load (no GL library), what `render` loads, and a missing,
# broken or stale draw library (LD_DEBUG=files: the loader's own account of what it mapped).
if(TARGET felis_draw)
  add_library(felis_draw_stale MODULE stale_draw_library.cpp)
  target_compile_options(felis_draw_stale PRIVATE ${FELIS_WARNINGS})
  add_dependencies(cli_tests felis_draw_stale)
  set(FELIS_STALE_DRAW_LIBRARY $<TARGET_FILE:felis_draw_stale>)
endif()
add_test(NAME cli_startup_libraries
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/startup_libraries_test.sh $<TARGET_FILE:felis>
          ${PROJECT_SOURCE_DIR}/sessions $<BOOL:${FELIS_BUILD_UI}> ${FELIS_STALE_DRAW_LIBRARY})
set_tests_properties(cli_startup_libraries PROPERTIES TIMEOUT 120)
