# felis_workbench: the interactive workbench (panels, undo/redo, the optimiser runner thread) and
# the script player that drives it headless. Builds on felis_ui (drawing) and felis_session.
add_library(felis_workbench
  src/runner.cpp
  src/document.cpp
  src/history.cpp
  src/out_dir.cpp
  src/workbench.cpp
  src/script.cpp
)
target_include_directories(felis_workbench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(felis_workbench PUBLIC felis_ui felis_script felis_session Threads::Threads
                                      PRIVATE PkgConfig::GLFW)
target_compile_options(felis_workbench PRIVATE ${FELIS_WARNINGS})
