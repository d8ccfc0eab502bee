# The felis executable: main.cpp owns the application context and registers one command per file
# in commands/ (a new command is a new file there plus one line in main.cpp). What draws — the
# bodies of `render` and `gui`, a study's figure — is in the draw library libfelis_draw.so, built
# beside the executable and loaded on first use (draw_library.hpp), so that the commands that draw
# nothing load no GL library.

# What the commands share (cli_support.hpp), in the executable and in the draw library.
add_library(felis_cli STATIC cli_support.cpp)
target_include_directories(felis_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(felis_cli PUBLIC felis_session CLI11::CLI11)
target_compile_options(felis_cli PRIVATE ${FELIS_WARNINGS})

file(GLOB_RECURSE FELIS_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
# Without FELIS_BUILD_UI the CLI builds without the drawing commands.
set(FELIS_UI_COMMAND_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/commands/render.cpp
                             ${CMAKE_CURRENT_SOURCE_DIR}/commands/gui.cpp
                             ${CMAKE_CURRENT_SOURCE_DIR}/commands/serve.cpp)
if(NOT FELIS_BUILD_UI)
  list(REMOVE_ITEM FELIS_COMMAND_SOURCES ${FELIS_UI_COMMAND_SOURCES})
endif()
add_executable(felis main.cpp draw_library.cpp ${FELIS_COMMAND_SOURCES})
if(TARGET felis_sanitizer_defaults)
  # A sanitizer build's options and suppressions (tests/sanitizers/defaults.cpp) go into the
  # executable alone: the draw library it loads runs under the executable's.
  target_link_libraries(felis PRIVATE felis_sanitizer_defaults)
endif()
# felis_plot_spec: a study describes its figure without any UI library; the draw library draws it.
target_link_libraries(felis PRIVATE felis_cli felis_session felis_png_text felis_plot_spec
                                    ${CMAKE_DL_LIBS})
target_compile_definitions(felis PRIVATE FELIS_VERSION="${PROJECT_VERSION}")
target_compile_options(felis PRIVATE ${FELIS_WARNINGS})

if(FELIS_BUILD_UI)
  # A MODULE: loaded with dlopen only, never linked against. The static libraries inside it keep
  # their symbols to themselves (--exclude-libs), so it exports felis_draw_library alone and its
  # copies of the engine and the session code never mix with the executable's.
  add_library(felis_draw MODULE draw/library.cpp draw/render.cpp draw/gui.cpp draw/serve.cpp)
  target_link_libraries(felis_draw PRIVATE felis_cli felis_ui felis_workbench felis_serve)
  target_compile_definitions(felis_draw PRIVATE FELIS_VERSION="${PROJECT_VERSION}")
  set_target_properties(felis_draw PROPERTIES CXX_VISIBILITY_PRESET hidden
                                              VISIBILITY_INLINES_HIDDEN ON)
  target_link_options(felis_draw PRIVATE -Wl,--exclude-libs,ALL)
  if(FELIS_SANITIZE STREQUAL "")
    # Every symbol resolved when it is linked, not when a frame first needs it. (A sanitizer's
    # runtime comes from the executable, so a sanitized library has undefined symbols by design.)
    target_link_options(felis_draw PRIVATE -Wl,-z,defs)
  endif()
  target_compile_options(felis_draw PRIVATE ${FELIS_WARNINGS})
  add_dependencies(felis felis_draw)  # building felis builds what it loads
  target_compile_definitions(felis PRIVATE FELIS_WITH_UI=1
                                           FELIS_DRAW_LIBRARY="$<TARGET_FILE_NAME:felis_draw>")
  set_source_files_properties(commands/gui.cpp commands/serve.cpp PROPERTIES
    COMPILE_DEFINITIONS "FELIS_PRESETS_DIR=\"${PROJECT_SOURCE_DIR}/sessions\"")
else()
  target_compile_definitions(felis PRIVATE FELIS_WITH_UI=0 FELIS_DRAW_LIBRARY="")
endif()
