// Loading the GL function table through a context's getproc.
#include "gl_api.hpp"

#include <stdexcept>
#include <string>

namespace felis::ui {

void GlApi::load(GlGetProc getproc) {
#define FELIS_GL_LOAD(type, name)                                                             \
  name = reinterpret_cast<type>(getproc("gl" #name));                                         \
  if (name == nullptr) {                                                                      \
    throw std::runtime_error("OpenGL function gl" #name " is not available in this context"); \
  }
  FELIS_GL_FUNCTIONS(FELIS_GL_LOAD)
#undef FELIS_GL_LOAD
}

TextureTarget create_texture_target(const GlApi& gl, int width, int height, int filter,
                                    const char* what) {
  TextureTarget target;
  gl.GenTextures(1, &target.texture);
  gl.BindTexture(GL_TEXTURE_2D, target.texture);
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  gl.BindTexture(GL_TEXTURE_2D, 0);
  gl.GenFramebuffers(1, &target.fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, target.fbo);
  gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, target.texture, 0);
  const bool complete = gl.CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  if (!complete) {
    gl.DeleteFramebuffers(1, &target.fbo);
    gl.DeleteTextures(1, &target.texture);
    throw std::runtime_error(std::string(what) + " is incomplete");
  }
  return target;
}

}  // namespace felis::ui
