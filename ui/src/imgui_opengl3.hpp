// Binding the ImGui OpenGL3 backend's loader to a context (see imgui_opengl3.cpp).
#pragma once

#include "felis/ui/backend.hpp"

namespace felis::ui {

// Loads the backend's GL functions through getproc; false when the context is older than 3.0.
bool load_imgui_opengl3(GlGetProc getproc);

}  // namespace felis::ui
