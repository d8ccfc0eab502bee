// The draw library seen from the executable: found beside /proc/self/exe, loaded with dlopen on
// the first call that draws, checked against this build (draw/draw_api.hpp) and kept loaded until
// the process ends. Commands that draw nothing never load it, so they map no GL library.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>

namespace felis::app {

namespace draw {
class Api;
}

// The library is missing, cannot be loaded, or is from another build. Its message says which
// file, why, and what to do; main reports it as an error (exit 1).
class DrawLibraryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class DrawLibrary {
 public:
  DrawLibrary() = default;
  DrawLibrary(const DrawLibrary&) = delete;
  DrawLibrary& operator=(const DrawLibrary&) = delete;
  ~DrawLibrary() = default;  // never unloaded: Mesa and GLFW keep state until exit

  // Whether this felis was built with the draw library (FELIS_BUILD_UI).
  [[nodiscard]] static bool built();
  // Where the library is: FELIS_DRAW_LIBRARY beside the executable's real path.
  [[nodiscard]] static std::filesystem::path path();
  // Throws DrawLibraryError when the library file is not there: a study checks before it runs
  // for hours, and loads the library only when it writes its figure.
  static void check_present();
  // Loads and checks the library on the first call; throws DrawLibraryError.
  const draw::Api& api();

 private:
  const draw::Api* api_ = nullptr;
};

}  // namespace felis::app
