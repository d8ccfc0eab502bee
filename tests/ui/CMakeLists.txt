# Tests of the renderer: headless pictures inspected pixel by pixel, and the window path under Xvfb.
# The input queue's rules, alone (it needs neither ImGui nor a display).
felis_test(input_tests input_test.cpp)
target_link_libraries(input_tests PRIVATE felis_input)

if(NOT TARGET felis_ui)  # FELIS_BUILD_UI=OFF
  return()
endif()
felis_test(ui_tests
  render_test.cpp
  plot_test.cpp
  plot_menu_test.cpp
  landing_test.cpp
)
target_link_libraries(ui_tests PRIVATE felis_ui felis_png_text)

# The window path needs an X server: the test binary runs under xvfb-run, and is skipped (exit 77)
# with a message when xvfb-run is not installed.
add_executable(ui_window_test window_test.cpp)
target_link_libraries(ui_window_test PRIVATE felis_ui GTest::gtest_main)
target_compile_options(ui_window_test PRIVATE ${FELIS_WARNINGS})
add_test(NAME ui_window_under_xvfb
  COMMAND sh -c "command -v xvfb-run >/dev/null 2>&1 || { echo 'SKIPPED: xvfb-run is missing (install the xvfb package) so the window path is not tested'; exit 77; }; exec xvfb-run -a -s '-screen 0 1280x800x24 -noreset' \"$0\"" $<TARGET_FILE:ui_window_test>)
# -noreset: an X server resets when its last client leaves, and a test that opens the next window
# while it resets fails to connect ("X11: Failed to open display :99", seen in the ASan suite right
# after a test closed its window). Never beside the other xvfb-run test: two `xvfb-run -a` started
# together can both pick :99, and the first to end takes down the server the other draws on.
set_tests_properties(ui_window_under_xvfb PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120
                                                     RESOURCE_LOCK xvfb)

# The command end to end (bad input exits 2, identical bytes from two processes).
if(TARGET felis)
  add_test(NAME ui_render_cli
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/render_cli_test.sh $<TARGET_FILE:felis> ${PROJECT_SOURCE_DIR}/sessions)
  set_tests_properties(ui_render_cli PROPERTIES TIMEOUT 120)
endif()
