// Render backends behind one interface (STYLE.md 7): an OpenGL 3.3 core context in a GLFW window or
// off-screen with OSMesa, chosen by --backend auto|window|headless. Both hand out the same getproc,
// so one binary draws the same picture either way.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace felis::ui {

class InputQueue;

using GlProc = void (*)();
using GlGetProc = GlProc (*)(const char*);

// An RGBA8 picture, rows top to bottom, alpha 255 everywhere.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  // width·height·4 bytes

  [[nodiscard]] bool empty() const { return rgba.empty(); }
  bool operator==(const Image&) const = default;
};

enum class BackendKind { kAuto, kWindow, kHeadless };

// "auto" / "window" / "headless"; parse throws std::invalid_argument naming the bad value.
const char* to_string(BackendKind kind);
BackendKind parse_backend(const std::string& name);

class RenderBackend {
 public:
  virtual ~RenderBackend() = default;

  [[nodiscard]] virtual bool is_headless() const = 0;
  [[nodiscard]] virtual GlGetProc getproc() const = 0;
  [[nodiscard]] virtual int width() const = 0;  // framebuffer size in pixels
  [[nodiscard]] virtual int height() const = 0;
  // The size in the units of the pointer's positions (a window's screen units; the framebuffer's
  // pixels off-screen).
  [[nodiscard]] virtual std::array<int, 2> window_size() const { return {width(), height()}; }
  // The GLFWwindow* of a window backend, nullptr when headless.
  [[nodiscard]] virtual void* native_window() const = 0;
  // True once the user asked to close the window (never for headless).
  [[nodiscard]] virtual bool should_close() const = 0;
  // Withdraws the close request (the application asks about unsaved changes first).
  virtual void keep_open() = 0;

  // Gives the off-screen framebuffer a new size (from the next frame on); a window's size is its
  // user's, so a window backend throws std::logic_error. Sizes as for create_backend.
  virtual void resize(int width, int height);

  // Makes the context current, processes window events and binds the default framebuffer.
  virtual void begin_frame() = 0;
  // The frame drawn since begin_frame, read back before end_frame: flipped to top-down rows, alpha
  // forced to 255.
  [[nodiscard]] virtual Image read_pixels() const;
  // Finishes the frame: swaps the window's buffers, or waits for the off-screen frame to complete.
  virtual void end_frame() = 0;

  // [SECTION] A window's input and rest (no-ops off-screen, where input comes from elsewhere)
  // From now on the window's keyboard, pointer, wheel and focus go into `queue` as events (during
  // begin_frame or wait_events), and nowhere else; nullptr stops it.
  virtual void attach_input(InputQueue* queue);
  // Waits until the window has an event (input, a resize, an expose) or wake() is called, at most
  // `seconds`; off-screen it just waits that long.
  virtual void wait_events(double seconds);
  // Ends a wait_events from any thread.
  virtual void wake() {}
  // The window was exposed or resized since the last begin_frame: it must be drawn again.
  [[nodiscard]] virtual bool damaged() const { return false; }
  // The pointer's shape for ImGui's ImGuiMouseCursor (a window shows it).
  virtual void set_mouse_cursor(int imgui_cursor) { (void)imgui_cursor; }
  // The clipboard: the system's for a window, the process's own off-screen.
  [[nodiscard]] virtual std::string clipboard() const { return clipboard_; }
  virtual void set_clipboard(const std::string& text) { clipboard_ = text; }

 private:
  std::string clipboard_;
};

struct BackendRequest {
  BackendKind kind = BackendKind::kAuto;
  int width = 1280;
  int height = 800;
  std::string title = "Felis";
  bool visible = true;  // a window backend maps its window (an invisible one still renders)
  // The smallest size a window may be given by its user (0: no limit); headless frames keep their
  // size.
  int min_width = 0;
  int min_height = 0;
};

struct BackendChoice {
  std::unique_ptr<RenderBackend> backend;
  std::string reason;  // e.g. "auto: no DISPLAY is set, using headless (OSMesa)"
};

// Creates the requested backend. auto tries the window when DISPLAY or WAYLAND_DISPLAY is set and
// GLFW can open it, and otherwise falls back to OSMesa; reason says which and why. Throws
// std::runtime_error when an explicitly requested backend cannot be created, and
// std::invalid_argument for a size outside 16…8192.
BackendChoice create_backend(const BackendRequest& request);

// The two implementations, for callers that need one in particular.
std::unique_ptr<RenderBackend> create_headless_backend(int width, int height);
std::unique_ptr<RenderBackend> create_window_backend(int width, int height,
                                                     const std::string& title, bool visible,
                                                     int min_width = 0, int min_height = 0);

}  // namespace felis::ui
