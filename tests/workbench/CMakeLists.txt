# Workbench tests (the UI is built only with FELIS_BUILD_UI=ON).
if(NOT TARGET felis_workbench)
  return()
endif()
felis_test(workbench_tests
  runner_test.cpp
  history_test.cpp
  script_test.cpp
  window_test.cpp
  layout_test.cpp
)
target_link_libraries(workbench_tests PRIVATE felis_workbench)
target_compile_definitions(workbench_tests PRIVATE
  FELIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FELIS_BINARY="$<TARGET_FILE:felis>")
add_dependencies(workbench_tests felis)
