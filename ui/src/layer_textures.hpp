// felis::ui::LayerCache on OpenGL: each slot a texture that holds a draw list rendered by ImGui's
// OpenGL3 backend into a framebuffer of its own, composited with premultiplied alpha.
#pragma once

#include <imgui.h>

#include <unordered_map>

#include "felis/ui/plot.hpp"

namespace felis::ui {

struct GlApi;

class LayerTextures final : public LayerCache {
 public:
  explicit LayerTextures(const GlApi& gl) : gl_(gl) {}
  ~LayerTextures() override;
  LayerTextures(const LayerTextures&) = delete;
  LayerTextures& operator=(const LayerTextures&) = delete;

  void draw(ImDrawList& into, ImGuiID id, ImDrawList& layer, ImVec2 min, ImVec2 max) override;
  // Frees the slots no draw used since the last call (once a frame, after ImGui::Render).
  void end_frame();

  [[nodiscard]] int renders() const override { return renders_; }

 private:
  struct Slot {
    unsigned fbo = 0, texture = 0;
    int x = 0, y = 0, width = 0, height = 0;
    ImVector<ImDrawVert> vertices;
    ImVector<ImDrawIdx> indices;
    ImVector<ImDrawCmd> commands;
    bool used = false;
  };
  void release(Slot& slot);
  void render(Slot& slot, ImDrawList& layer);

  const GlApi& gl_;
  std::unordered_map<ImGuiID, Slot> slots_;
  int renders_ = 0;
};

}  // namespace felis::ui
