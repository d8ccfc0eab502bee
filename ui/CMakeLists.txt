# felis_ui: the renderer (GLFW window or OSMesa off-screen), the 3D view, the plot widget, the
# dashboard and snapshots/animations. Links no -lGL: every GL function comes from the context's
# getproc (PLATFORM.md), so one binary draws both with and without a display.
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)

set(FELIS_IMGUI_OPENGL3_SOURCE
    /usr/share/doc/libimgui-dev/examples/backends/imgui_impl_opengl3.cpp
    CACHE FILEPATH "Dear ImGui's OpenGL3 backend source (Debian libimgui-dev)")
if(NOT EXISTS ${FELIS_IMGUI_OPENGL3_SOURCE})
  message(FATAL_ERROR "ImGui OpenGL3 backend source not found at ${FELIS_IMGUI_OPENGL3_SOURCE}: "
                      "install libimgui-dev or set FELIS_IMGUI_OPENGL3_SOURCE")
endif()

add_library(felis_ui
  src/backend.cpp
  src/backend_osmesa.cpp
  src/backend_glfw.cpp
  src/gl_api.cpp
  src/imgui_opengl3.cpp
  src/layer_textures.cpp
  src/renderer.cpp
  src/scene.cpp
  src/plot.cpp
  src/view_model.cpp
  src/dashboard.cpp
  src/snapshot.cpp
  src/text_fit.cpp
)
target_include_directories(felis_ui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(felis_ui PUBLIC felis_engine felis_io felis_keys felis_input felis_plot_spec PkgConfig::IMGUI
                               PRIVATE felis_png_text PkgConfig::OSMESA PkgConfig::GLFW)
target_compile_options(felis_ui PRIVATE ${FELIS_WARNINGS})
# Third-party source: ImGui's backend is compiled as shipped, with its own warning level.
# Its loader (imgui_impl_opengl3_loader.h, 1.86) declares `GL3WglProc ptr[53]` in a union whose
# other member holds the 54 functions it loads, so filling ptr[53] stays inside the union but is
# out of the array's bounds: UBSan's bounds check is off for this one file.
set(FELIS_IMGUI_OPENGL3_OPTIONS -w)
if(FELIS_SANITIZE STREQUAL "address")
  list(APPEND FELIS_IMGUI_OPENGL3_OPTIONS -fno-sanitize=bounds)
endif()
set_source_files_properties(src/imgui_opengl3.cpp PROPERTIES
  COMPILE_DEFINITIONS "FELIS_IMGUI_OPENGL3_SOURCE=\"${FELIS_IMGUI_OPENGL3_SOURCE}\""
  INCLUDE_DIRECTORIES "/usr/include/imgui/backends"
  COMPILE_OPTIONS "${FELIS_IMGUI_OPENGL3_OPTIONS}")
target_include_directories(felis_ui PRIVATE /usr/include/imgui/backends)
add_subdirectory(workbench)
add_subdirectory(serve)  # felis serve: the workbench in a browser
