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
  view_test.cpp
  root_test.cpp
  drag_test.cpp
  result_test.cpp
  recovery_test.cpp
)
target_link_libraries(workbench_tests PRIVATE felis_workbench)
target_compile_definitions(workbench_tests PRIVATE
  FELIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FELIS_BINARY="$<TARGET_FILE:felis>")
add_dependencies(workbench_tests felis)

# The workbench in a real window: the test binary runs under xvfb-run (skipped, exit 77, with a
# message when xvfb-run is missing), and xdotool types and clicks into it (window_input_test.cpp). Its screenshots stay in the build folder to be looked at.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
add_executable(workbench_window_test window_layout_test.cpp window_input_test.cpp)
target_link_libraries(workbench_window_test PRIVATE felis_workbench PkgConfig::GLFW
                                                    GTest::gtest_main)
target_compile_options(workbench_window_test PRIVATE ${FELIS_WARNINGS})
target_compile_definitions(workbench_window_test PRIVATE
  FELIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FELIS_SHOT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_test(NAME workbench_window_under_xvfb
  COMMAND sh -c "command -v xvfb-run >/dev/null 2>&1 || { echo 'SKIPPED: xvfb-run is missing (install the xvfb package) so the window path is not tested'; exit 77; }; exec xvfb-run -a -s '-screen 0 1920x1080x24 -noreset' \"$0\"" $<TARGET_FILE:workbench_window_test>)
# -noreset and RESOURCE_LOCK: see ui_window_under_xvfb (tests/ui/CMakeLists.txt).
set_tests_properties(workbench_window_under_xvfb PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                                                            RESOURCE_LOCK xvfb)

# `felis gui` itself under Xvfb: a click on a grid over the whole window, then modifiers and
# shortcuts tapped at 1 ms after each; the process must live (it aborted on the first Ctrl+A).
if(TARGET felis)
  add_test(NAME workbench_window_taps
    COMMAND sh -c "command -v xvfb-run >/dev/null 2>&1 || { echo 'SKIPPED: xvfb-run is missing (install the xvfb package)'; exit 77; }; exec xvfb-run -a -s '-screen 0 1280x800x24 -noreset' sh \"$0\" \"$1\" \"$2\""
            ${CMAKE_CURRENT_SOURCE_DIR}/window_taps_test.sh $<TARGET_FILE:felis>
            ${PROJECT_SOURCE_DIR}/sessions/paper.json)
  set_tests_properties(workbench_window_taps PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600
                                                        RESOURCE_LOCK xvfb)
endif()
