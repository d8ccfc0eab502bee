#include "layer_textures.hpp"

#include <imgui_impl_opengl3.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "gl_api.hpp"

namespace felis::ui {
namespace {

// Room around the layer's rectangle for the antialiased fringe of lines drawn on its edge.
constexpr float kPad = 2.0f;

template <typename T>
bool same_bytes(const ImVector<T>& a, const ImVector<T>& b) {
  return a.Size == b.Size && (a.Size == 0 || std::memcmp(a.Data, b.Data, a.size_in_bytes()) == 0);
}

bool same_commands(const ImVector<ImDrawCmd>& a, const ImVector<ImDrawCmd>& b) {
  if (a.Size != b.Size) return false;
  for (int i = 0; i < a.Size; ++i) {
    const ImDrawCmd& p = a[i];
    const ImDrawCmd& q = b[i];
    if (p.ClipRect.x != q.ClipRect.x || p.ClipRect.y != q.ClipRect.y ||
        p.ClipRect.z != q.ClipRect.z || p.ClipRect.w != q.ClipRect.w ||
        p.TextureId != q.TextureId || p.VtxOffset != q.VtxOffset || p.IdxOffset != q.IdxOffset ||
        p.ElemCount != q.ElemCount || p.UserCallback != q.UserCallback) {
      return false;
    }
  }
  return true;
}

// The layer's texture holds colours already multiplied by alpha (ImGui's blend over a transparent
// target computes exactly that), so it goes over the frame with (1, 1 − α): the same pixels as
// drawing the layer's triangles there, up to rounding to 8 bits once more.
void premultiplied_blend(const ImDrawList* /*list*/, const ImDrawCmd* command) {
  const auto* gl = static_cast<const GlApi*>(command->UserCallbackData);
  gl->BlendFuncSeparate(GL_ONE, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
}

}  // namespace

LayerTextures::~LayerTextures() {
  for (auto& [id, slot] : slots_) release(slot);
}

void LayerTextures::release(Slot& slot) {
  gl_.DeleteFramebuffers(1, &slot.fbo);
  gl_.DeleteTextures(1, &slot.texture);
  slot.fbo = 0;
  slot.texture = 0;
}

void LayerTextures::draw(ImDrawList& into, ImGuiID id, ImDrawList& layer, ImVec2 min, ImVec2 max) {
  layer._PopUnusedDrawCmd();
  const int x = static_cast<int>(std::floor(min.x - kPad));
  const int y = static_cast<int>(std::floor(min.y - kPad));
  const int width = static_cast<int>(std::ceil(max.x + kPad)) - x;
  const int height = static_cast<int>(std::ceil(max.y + kPad)) - y;
  if (width < 1 || height < 1) return;
  // Two layers drawn under one id in a frame must not share a texture: the second gets its own.
  while (slots_[id].used) id = id * 0x9E3779B1u + 1u;
  Slot& slot = slots_[id];
  slot.used = true;
  const bool same_place = slot.texture != 0 && slot.x == x && slot.y == y && slot.width == width &&
                          slot.height == height;
  if (!same_place || !same_bytes(slot.vertices, layer.VtxBuffer) ||
      !same_bytes(slot.indices, layer.IdxBuffer) ||
      !same_commands(slot.commands, layer.CmdBuffer)) {
    if (slot.texture == 0 || slot.width != width || slot.height != height) {
      release(slot);
      const TextureTarget target =
          create_texture_target(gl_, width, height, GL_NEAREST, "a plot layer's framebuffer");
      slot.texture = target.texture;
      slot.fbo = target.fbo;
    }
    slot.x = x;
    slot.y = y;
    slot.width = width;
    slot.height = height;
    render(slot, layer);
  }
  const ImVec2 p0(static_cast<float>(x), static_cast<float>(y));
  const ImVec2 p1(static_cast<float>(x + width), static_cast<float>(y + height));
  into.AddCallback(&premultiplied_blend, const_cast<GlApi*>(&gl_));
  // Rows are bottom-up in the texture.
  into.AddImage(reinterpret_cast<ImTextureID>(static_cast<std::intptr_t>(slot.texture)), p0, p1,
                ImVec2(0, 1), ImVec2(1, 0));
  into.AddCallback(ImDrawCallback_ResetRenderState, nullptr);
}

void LayerTextures::render(Slot& slot, ImDrawList& layer) {
  slot.vertices = layer.VtxBuffer;
  slot.indices = layer.IdxBuffer;
  slot.commands = layer.CmdBuffer;
  ImDrawList* lists[] = {&layer};
  ImDrawData data;
  data.Valid = true;
  data.CmdLists = lists;
  data.CmdListsCount = 1;
  data.TotalVtxCount = layer.VtxBuffer.Size;
  data.TotalIdxCount = layer.IdxBuffer.Size;
  data.DisplayPos = ImVec2(static_cast<float>(slot.x), static_cast<float>(slot.y));
  data.DisplaySize = ImVec2(static_cast<float>(slot.width), static_cast<float>(slot.height));
  data.FramebufferScale = ImVec2(1.0f, 1.0f);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, slot.fbo);
  gl_.Viewport(0, 0, slot.width, slot.height);
  gl_.Disable(GL_SCISSOR_TEST);
  gl_.ClearColor(0.0f, 0.0f, 0.0f, 0.0f);
  gl_.Clear(GL_COLOR_BUFFER_BIT);
  ImGui_ImplOpenGL3_RenderDrawData(&data);
  gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);
  ++renders_;
}

void LayerTextures::end_frame() {
  for (auto it = slots_.begin(); it != slots_.end();) {
    if (!it->second.used) {
      release(it->second);
      it = slots_.erase(it);
    } else {
      it->second.used = false;
      ++it;
    }
  }
}

}  // namespace felis::ui
