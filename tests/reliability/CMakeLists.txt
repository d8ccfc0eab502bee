# Reliability: the kill-during-save trial, the bad-input table of docs/bad-input.md (each row run
# against the felis binary), stored sessions of every format version, interrupted optimisation.
add_executable(felis_save_loop save_loop.cpp)
target_link_libraries(felis_save_loop PRIVATE felis_session)
target_compile_options(felis_save_loop PRIVATE ${FELIS_WARNINGS})

felis_test(reliability_tests
  kill_during_save_test.cpp
  bad_input_test.cpp
  versions_test.cpp
  interrupt_test.cpp
  outputs_test.cpp
)
find_package(ZLIB REQUIRED)  # tests/support/png_files.hpp: the PNG rows
target_link_libraries(reliability_tests PRIVATE felis_session ZLIB::ZLIB)
add_dependencies(reliability_tests felis_save_loop felis)
target_compile_definitions(reliability_tests PRIVATE
  FELIS_SAVE_LOOP="$<TARGET_FILE:felis_save_loop>"
  FELIS_BINARY="$<TARGET_FILE:felis>"
  FELIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FELIS_VERSIONS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/versions"
  # The rows of `felis gui` need the workbench, built with the UI.
  FELIS_HAS_GUI=$<BOOL:${FELIS_BUILD_UI}>)

# The optimiser thread against a UI thread (needs the workbench, built with the UI).
if(TARGET felis_workbench)
  felis_test(reliability_runner_tests runner_concurrency_test.cpp)
  target_link_libraries(reliability_runner_tests PRIVATE felis_workbench)
endif()
