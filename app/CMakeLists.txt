# The felis executable: main.cpp owns the application context and registers one command per file
# in commands/ (a new command is a new file there plus one line in main.cpp).
if(TARGET felis_sanitizer_defaults)
  link_libraries(felis_sanitizer_defaults)  # executables of a sanitizer build
endif()
file(GLOB FELIS_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
# The commands that draw need the UI libraries; without FELIS_BUILD_UI the CLI builds without them.
set(FELIS_UI_COMMAND_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/commands/render.cpp
                             ${CMAKE_CURRENT_SOURCE_DIR}/commands/gui.cpp)
if(NOT FELIS_BUILD_UI)
  list(REMOVE_ITEM FELIS_COMMAND_SOURCES ${FELIS_UI_COMMAND_SOURCES})
endif()
add_executable(felis main.cpp cli_support.cpp ${FELIS_COMMAND_SOURCES})
target_include_directories(felis PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(felis PRIVATE felis_session felis_png_text CLI11::CLI11)
if(FELIS_BUILD_UI)
  target_link_libraries(felis PRIVATE felis_ui)  # `felis render` (commands/render.cpp)
  target_link_libraries(felis PRIVATE felis_workbench)  # `felis gui` (commands/gui.cpp)
  set_source_files_properties(commands/gui.cpp PROPERTIES
    COMPILE_DEFINITIONS "FELIS_PRESETS_DIR=\"${PROJECT_SOURCE_DIR}/sessions\"")
  target_compile_definitions(felis PRIVATE FELIS_WITH_UI=1)
endif()
target_compile_definitions(felis PRIVATE FELIS_VERSION="${PROJECT_VERSION}")
target_compile_options(felis PRIVATE ${FELIS_WARNINGS})
