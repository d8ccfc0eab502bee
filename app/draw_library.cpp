// Finding, loading and checking the draw library (draw_library.hpp).
#include "draw_library.hpp"

#include <dlfcn.h>

#include <cstring>
#include <system_error>

#if FELIS_WITH_UI
#include "draw/draw_api.hpp"
#endif

namespace felis::app {

namespace {

constexpr const char* kRebuild =
    "it is built beside felis with the UI (cmake --build BUILD); `felis render`, `felis gui` and "
    "the studies' figures need it";

}  // namespace

bool DrawLibrary::built() {
  return FELIS_WITH_UI != 0;
}

std::filesystem::path DrawLibrary::path() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) {
    throw DrawLibraryError("cannot find the draw library: /proc/self/exe: " + ec.message());
  }
  return exe.parent_path() / FELIS_DRAW_LIBRARY;
}

void DrawLibrary::check_present() {
  if (!built()) {
    throw DrawLibraryError(
        "this felis was built without the UI (FELIS_BUILD_UI=OFF): it draws "
        "nothing");
  }
  const std::filesystem::path file = path();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw DrawLibraryError("the draw library " + file.string() + " is missing: " + kRebuild);
  }
}

const draw::Api& DrawLibrary::api() {
  if (api_ != nullptr) return *api_;
  check_present();
#if FELIS_WITH_UI
  const std::filesystem::path file = path();
  // RTLD_NOW: a symbol the library or one of its GL libraries lacks is an error here, with a
  // message, not a crash halfway through a frame. Never closed (Mesa and GLFW keep state).
  void* handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* why = ::dlerror();
    throw DrawLibraryError("cannot load the draw library " + file.string() + ": " +
                           (why != nullptr ? why : "unknown reason") + " (" + kRebuild + ")");
  }
  const auto entry = reinterpret_cast<draw::EntryPoint>(::dlsym(handle, draw::kEntryPoint));
  if (entry == nullptr) {
    throw DrawLibraryError(file.string() + " is not a felis draw library (it has no " +
                           draw::kEntryPoint + "): " + kRebuild);
  }
  const draw::LibraryInfo* info = entry();
  const bool same = info != nullptr && info->interface_version == draw::kInterfaceVersion &&
                    info->felis_version != nullptr &&
                    std::strcmp(info->felis_version, FELIS_VERSION) == 0 &&
                    info->layout == draw::layout_fingerprint() && info->api != nullptr;
  if (!same) {
    std::string theirs = "no version";
    if (info != nullptr) {
      theirs = "draw interface " + std::to_string(info->interface_version) + ", felis " +
               (info->felis_version != nullptr ? info->felis_version : "?") +
               (info->layout == draw::layout_fingerprint() ? "" : ", other types");
    }
    throw DrawLibraryError("the draw library " + file.string() +
                           " is from another build of felis (" + theirs +
                           "; this felis: draw "
                           "interface " +
                           std::to_string(draw::kInterfaceVersion) + ", felis " + FELIS_VERSION +
                           "): rebuild it (cmake --build BUILD)");
  }
  api_ = info->api;
#endif
  return *api_;
}

}  // namespace felis::app
