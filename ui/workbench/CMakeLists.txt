# felis_workbench: the interactive workbench (panels, undo/redo, the optimiser runner thread) and
# the script player that drives it headless. Builds on felis_ui (drawing) and felis_session.
add_library(felis_workbench
  src/runner.cpp
  src/document.cpp
  src/history.cpp
  src/out_dir.cpp
  src/view_settings.cpp
  src/workbench.cpp
  src/layout.cpp
  src/workbench_edits.cpp
  src/workbench_files.cpp
  src/workbench_export.cpp
  src/recovery.cpp
  src/panels/controls_panel.cpp
  src/panels/files_panel.cpp
  src/panels/help_panel.cpp
  src/panels/results_panel.cpp
  src/panels/run_panel.cpp
  src/panels/settings_panel.cpp
  src/panels/view_panel.cpp
  src/script.cpp
  src/window_loop.cpp
)
target_include_directories(felis_workbench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(felis_workbench PUBLIC felis_ui felis_script felis_session Threads::Threads)
target_compile_options(felis_workbench PRIVATE ${FELIS_WARNINGS})
