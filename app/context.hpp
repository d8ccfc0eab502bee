// The application context of the felis executable, owned by main and handed to every command
// (STYLE.md #8: no hidden globals).
#pragma once

#include <iostream>
#include <string>

namespace felis::app {

class DrawLibrary;

struct Context {
  std::ostream* out = &std::cout;  // results (summaries, --json)
  std::ostream* err = &std::cerr;  // progress and errors
  bool err_is_terminal = false;    // stderr is a TTY: progress as a bar updated in place
  int exit_code = 0;               // what main returns when no error was thrown
  // The drawing commands' library, loaded on first use (draw_library.hpp); main owns it.
  DrawLibrary* draw = nullptr;
};

}  // namespace felis::app
