// Finding text cut off by its clip rectangle in a frame's draw data (text_fit.hpp).
#include "felis/ui/text_fit.hpp"

#include <algorithm>

namespace felis::ui {

std::vector<ClippedText> clipped_text(const ImDrawData& draw_data,
                                      const std::vector<std::string>& scrolling, float tolerance) {
  std::vector<ClippedText> out;
  const ImTextureID font = ImGui::GetIO().Fonts->TexID;
  const ImFontAtlas& atlas = *ImGui::GetIO().Fonts;
  const ImVec2 white = atlas.TexUvWhitePixel;
  // Thick anti-aliased lines sample the atlas's baked lines (not the white pixel): not glyphs.
  ImVec4 lines(1e30f, 1e30f, -1e30f, -1e30f);
  for (const ImVec4& uv : atlas.TexUvLines) {
    lines = ImVec4(std::min(lines.x, uv.x), std::min(lines.y, uv.y), std::max(lines.z, uv.z),
                   std::max(lines.w, uv.w));
  }
  const auto in_lines = [&](ImVec2 uv) {
    return uv.x >= lines.x && uv.x <= lines.z && uv.y >= lines.y && uv.y <= lines.w;
  };
  for (int l = 0; l < draw_data.CmdListsCount; ++l) {
    const ImDrawList& list = *draw_data.CmdLists[l];
    const std::string owner = list._OwnerName != nullptr ? list._OwnerName : "";
    const bool scrolls = std::any_of(scrolling.begin(), scrolling.end(), [&](const std::string& s) {
      return owner.find(s) != std::string::npos;
    });
    for (const ImDrawCmd& cmd : list.CmdBuffer) {
      if (cmd.UserCallback != nullptr || cmd.TextureId != font) continue;
      const ImVec4& c = cmd.ClipRect;
      // Glyphs are quads of four vertices with the atlas's texture coordinates; a shape's
      // vertices all sample the white pixel.
      for (unsigned int i = 0; i + 6 <= cmd.ElemCount; i += 6) {
        ImVec2 min(1e30f, 1e30f), max(-1e30f, -1e30f);
        bool glyph = true;
        for (unsigned int k = 0; k < 6; ++k) {
          const ImDrawVert& v = list.VtxBuffer[static_cast<int>(
              cmd.VtxOffset + list.IdxBuffer[static_cast<int>(cmd.IdxOffset + i + k)])];
          if ((v.uv.x == white.x && v.uv.y == white.y) || in_lines(v.uv)) glyph = false;
          min = ImVec2(std::min(min.x, v.pos.x), std::min(min.y, v.pos.y));
          max = ImVec2(std::max(max.x, v.pos.x), std::max(max.y, v.pos.y));
        }
        if (!glyph || max.x <= min.x || max.y <= min.y) continue;
        // A glyph wholly outside is culled text of a scrolled region or beyond a cell, as is one
        // cut at a scrolling window's top or bottom; what counts is a glyph partly inside.
        const bool inside_x = max.x > c.x && min.x < c.z;
        const bool inside_y = max.y > c.y && min.y < c.w;
        if (!inside_x || !inside_y) continue;
        const bool cut_x = min.x < c.x - tolerance || max.x > c.z + tolerance;
        const bool cut_y = !scrolls && (min.y < c.y - tolerance || max.y > c.w + tolerance);
        if (cut_x || cut_y) {
          out.push_back({owner, min, max, ImVec2(c.x, c.y), ImVec2(c.z, c.w)});
          break;
        }
      }
    }
  }
  return out;
}

}  // namespace felis::ui
