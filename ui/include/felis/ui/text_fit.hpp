// Whether every text of a frame fits where it is drawn, from ImGui's own draw data: a glyph whose
// quad reaches past its command's clip rectangle is text cut off by a panel, a table cell or the
// window (ImGui culls and scissors it, so part of the text is missing on screen). Used by the
// layout tests and by the script action check_layout.
#pragma once

#include <imgui.h>

#include <string>
#include <vector>

namespace felis::ui {

struct ClippedText {
  std::string window;  // the draw list's owner window ("workbench/results_…")
  ImVec2 min, max;     // the glyph's quad [px]
  ImVec2 clip_min, clip_max;
};

// The glyphs of draw_data drawn with the font atlas (not its white pixel: shapes) that reach more
// than tolerance pixels past their clip rectangle, at most one per draw command. A window whose
// name contains one of scrolling is allowed to cut text at its top and bottom (it scrolls).
std::vector<ClippedText> clipped_text(const ImDrawData& draw_data,
                                      const std::vector<std::string>& scrolling = {},
                                      float tolerance = 1.0f);

}  // namespace felis::ui
