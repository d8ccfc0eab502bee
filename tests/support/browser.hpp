// A headless Chromium for tests, driven over the DevTools protocol on --remote-debugging-pipe
// (NUL-terminated JSON on fds 3 and 4, puppeteer's pipe transport) so that no node/npm is needed.
// Every call blocks; every wait has a timeout and throws std::runtime_error naming what it waited
// for, with the last lines of Chromium's stderr when Chromium died. One thread at a time.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <deque>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace felis::testing {

struct BrowserOptions {
  int width = 1280;  // viewport in CSS pixels (device scale factor 1)
  int height = 800;
  double timeout_seconds = 30;  // for each protocol call, page load and the start itself
};

class Browser {
 public:
  // The Chromium binary: $FELIS_CHROMIUM, else chromium / chromium-browser / google-chrome on
  // PATH; nullopt when there is none.
  static std::optional<std::string> find_chromium();

  // Starts Chromium headless with a fresh profile in a temporary directory and attaches to one
  // new page (about:blank) with the viewport of `options`. Throws when there is no Chromium, it
  // fails to start or the page cannot be attached.
  explicit Browser(BrowserOptions options = {});
  // Browser.close, SIGKILL to Chromium's process group after a grace period, then the profile
  // directory is removed. Never throws.
  ~Browser();
  Browser(const Browser&) = delete;
  Browser& operator=(const Browser&) = delete;

  // Page.navigate, then waits for the page's load event; throws on a navigation error
  // (net::ERR_FILE_NOT_FOUND, an invalid URL).
  void navigate(const std::string& url);
  // The value of a JavaScript expression (returnByValue, promises awaited); undefined is null.
  // Throws with the exception's text when the expression throws.
  nlohmann::json evaluate(const std::string& js);
  // Polls evaluate(js_condition) every 50 ms until it is truthy; an exception in the condition
  // counts as false. Throws naming the condition (and its last exception) after timeout_seconds.
  void wait_for(const std::string& js_condition, double timeout_seconds);
  // The viewport as a PNG (Page.captureScreenshot).
  std::vector<std::uint8_t> screenshot_png();
  // Emulation.setDeviceMetricsOverride with device scale factor 1.
  void set_viewport(int width, int height);

  // Mouse input in CSS pixels of the viewport; button 0 left, 1 middle, 2 right (DOM numbering).
  // Buttons held down are reported in later moves, so down, move, up is a drag.
  void mouse_move(double x, double y);
  void mouse_down(double x, double y, int button = 0);
  void mouse_up(double x, double y, int button = 0);
  void click(double x, double y);  // move, press, release with clickCount 1
  // A wheel event at (x, y); dy > 0 scrolls down (the DOM WheelEvent's deltaY has dy's sign).
  void wheel(double x, double y, double dx, double dy);
  // rawKeyDown then keyUp. modifiers: Alt=1 Ctrl=2 Meta=4 Shift=8; key("z", "KeyZ", 90, 2) is
  // Ctrl+Z. Produces no text: type text with insert_text.
  void key(const std::string& key, const std::string& code, int windows_key_code,
           int modifiers = 0);
  void insert_text(const std::string& text);  // Input.insertText into the focused element

  // console.* calls, uncaught exceptions and log entries seen so far, one line each, for failure
  // messages.
  std::vector<std::string> console_messages() const { return console_; }
  // Chromium's process id (the leader of its process group); -1 once it has ended.
  pid_t pid() const { return pid_; }

 private:
  using Clock = std::chrono::steady_clock;

  void start(const std::string& chromium);
  void shutdown() noexcept;
  // Sends a command (to the page session unless browser_level) and waits for its reply.
  nlohmann::json call(const std::string& method,
                      const nlohmann::json& params = nlohmann::json::object(),
                      bool browser_level = false);
  // Waits for an event of the page session, taking it from the queue if it came already.
  nlohmann::json wait_event(const std::string& method, const std::string& what);
  void send(const nlohmann::json& message);
  // The next message, reading the pipe until the deadline; throws naming `what` on a timeout.
  nlohmann::json read_message(Clock::time_point deadline, const std::string& what);
  void record_event(nlohmann::json event);
  // Chromium closed its pipe: throws how it ended (it is reaped if it exits within 5 s).
  [[noreturn]] void chromium_died(const std::string& what);
  [[noreturn]] void chromium_ended(const std::string& how, const std::string& what);
  // Waits up to `seconds` for Chromium to exit; then kills the rest of its process group and
  // reaps it. Its wait status, or nullopt while it runs.
  std::optional<int> reap(double seconds);
  void dispatch_mouse(const std::string& type, double x, double y, int button, int click_count);
  std::string stderr_tail() const;

  BrowserOptions options_;
  pid_t pid_ = -1;
  int to_chromium_ = -1;    // our end of Chromium's fd 3
  int from_chromium_ = -1;  // our end of Chromium's fd 4
  std::string ended_;       // how Chromium ended ("was killed by signal 9"), once it has
  std::string profile_dir_;
  std::string stderr_path_;
  std::string buffer_;  // bytes read but not yet split at a NUL
  int next_id_ = 1;
  std::string target_id_;
  std::string session_id_;
  int buttons_ = 0;  // held mouse buttons, DOM `buttons` bitmask
  std::deque<nlohmann::json> events_;
  std::vector<std::string> console_;
};

// Base64 (RFC 4648, padding optional, whitespace skipped) to bytes; throws on another character.
std::vector<std::uint8_t> base64_decode(std::string_view text);

}  // namespace felis::testing
