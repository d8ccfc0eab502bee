// The draw library's commands (render.cpp, gui.cpp), which library.cpp hands to the executable.
#pragma once

#include "context.hpp"
#include "draw/draw_api.hpp"

namespace felis::app::draw {

void run_render(const RenderOptions& options, Context& context);
void run_gui(const GuiOptions& options, const Context& context);
void run_serve(const ServeOptions& options, const Context& context);

}  // namespace felis::app::draw
