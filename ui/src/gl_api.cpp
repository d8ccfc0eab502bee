// Loading the GL function table through a context's getproc.
#include "gl_api.hpp"

#include <stdexcept>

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

}  // namespace felis::ui
