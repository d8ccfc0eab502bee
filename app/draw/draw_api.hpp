// The interface between the felis executable and its draw library (libfelis_draw.so, built beside
// it): everything that opens a GL context — `felis render`, `felis gui` and a study's figure — is
// in the library, which the executable loads on first use (draw_library.hpp), so the commands that
// draw nothing map no GL, OSMesa, LLVM or GLFW library. Both sides compile this header; the
// library exports one C function, felis_draw_library(), and the executable refuses a library whose
// interface version, felis version or layout of the types below differs from its own.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "context.hpp"
#include "felis/io/files.hpp"
#include "felis/session/session.hpp"
#include "felis/ui/plot_spec.hpp"

namespace felis::app::draw {

// `felis render`'s options as given on the command line (commands/render.cpp registers them).
struct RenderOptions {
  std::string session_path;
  std::string output;
  std::string size = "1280x800";
  std::optional<double> time;
  std::string view = "dashboard";
  int ghosts = 0;
  std::string backend = "auto";
  std::string angles;
  std::string camera;
  bool animate = false;
  double fps = 25.0;
  std::vector<std::string> settings;
};

// `felis gui`'s options as given on the command line (commands/gui.cpp registers them).
struct GuiOptions {
  std::string session_path;
  std::string backend = "auto";
  bool headless = false;
  std::string script_path;
  std::string out_dir;
  std::string size = "1280x800";
  double scale = 0.0;  // 0: the session's (its ui block), else 1
  std::string presets_dir;
  std::string recent_file;
  bool recent_given = false;  // --recent was on the command line (even as an empty path)
};

// `felis serve`'s options as given on the command line (commands/serve.cpp registers them).
struct ServeOptions {
  std::string session_path;
  std::string bind = "127.0.0.1";
  int port = 8765;
  std::string root = ".";
  double scale = 0.0;
  std::string presets_dir;
  int max_connections = 16;
  double idle_timeout = 120.0;  // seconds
  int jpeg_quality = 85;
};

// What the library does. Errors are thrown as from any command: SessionError for bad input (exit
// 2), other exceptions for internal errors.
class Api {
 public:
  // `felis render` and `felis gui`, whole.
  virtual void render(const RenderOptions& options, Context& context) const = 0;
  virtual void gui(const GuiOptions& options, Context& context) const = 0;
  virtual void serve(const ServeOptions& options, Context& context) const = 0;
  // A figure alone, as ui::write_plot_png writes it (felis/ui/snapshot.hpp).
  virtual void write_plot_png(const std::filesystem::path& path, const ui::PlotSpec& spec,
                              const io::Inputs& inputs, std::string_view session) const = 0;

 protected:
  Api() = default;
  ~Api() = default;  // the library owns its one instance
};

// Raised when a change to this header changes what the two sides exchange.
inline constexpr std::uint32_t kInterfaceVersion = 2;

// The sizes and alignments of the types the interface passes, folded into one number: a library
// built against another Session, another set of options or another standard library is refused
// even when nobody raised kInterfaceVersion.
constexpr std::uint64_t layout_fingerprint() {
  std::uint64_t hash = 1469598103934665603ull;  // FNV-1a over the sizes
  for (const std::size_t size :
       {sizeof(RenderOptions), alignof(RenderOptions), sizeof(GuiOptions), alignof(GuiOptions),
        sizeof(ServeOptions), alignof(ServeOptions), sizeof(Context), sizeof(Session),
        alignof(Session), sizeof(ui::PlotSpec), sizeof(ui::PlotSeries), sizeof(ui::PlotTarget),
        sizeof(io::Inputs), sizeof(io::FileId), sizeof(std::string), sizeof(std::filesystem::path),
        sizeof(SessionError)}) {
    hash = (hash ^ size) * 1099511628211ull;
  }
  return hash;
}

// What felis_draw_library() returns. Its first three members keep their types and order in every
// version, so that any executable can read them from any library before it uses `api`.
struct LibraryInfo {
  std::uint32_t interface_version;
  const char* felis_version;  // FELIS_VERSION of the build
  std::uint64_t layout;       // layout_fingerprint() of the build
  const Api* api;
};

// The one symbol the library exports.
inline constexpr const char* kEntryPoint = "felis_draw_library";
using EntryPoint = const LibraryInfo* (*)();

}  // namespace felis::app::draw
