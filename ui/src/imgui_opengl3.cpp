// Dear ImGui's OpenGL3 renderer backend, compiled here with its loader bound to our context's
// getproc (PLATFORM.md: the copy inside libimgui.a dlopens glvnd's libGL, which cannot drive
// OSMesa).
#define IMGL3W_IMPL
#include <imgui_impl_opengl3_loader.h>
#define IMGUI_IMPL_OPENGL_LOADER_CUSTOM
#include FELIS_IMGUI_OPENGL3_SOURCE

#include "imgui_opengl3.hpp"

namespace felis::ui {

bool load_imgui_opengl3(GlGetProc getproc) {
  return imgl3wInit2(getproc) == GL3W_OK;
}

}  // namespace felis::ui
