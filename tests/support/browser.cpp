// A headless Chromium driven over the DevTools protocol on --remote-debugging-pipe: see
// browser.hpp.
//
// [SECTION] Helpers (base64, paths, time)
// [SECTION] Process: start and shutdown
// [SECTION] Transport: NUL-terminated JSON on the pipes
// [SECTION] Page: navigate, evaluate, screenshot, input
#include "browser.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace felis::testing {

// [SECTION] Helpers (base64, paths, time)

std::vector<std::uint8_t> base64_decode(std::string_view text) {
  std::vector<std::uint8_t> bytes;
  bytes.reserve(text.size() / 4 * 3);
  std::uint32_t bits = 0;
  int bit_count = 0;
  for (const char c : text) {
    std::uint32_t value = 0;
    if (c >= 'A' && c <= 'Z')
      value = static_cast<std::uint32_t>(c - 'A');
    else if (c >= 'a' && c <= 'z')
      value = static_cast<std::uint32_t>(c - 'a' + 26);
    else if (c >= '0' && c <= '9')
      value = static_cast<std::uint32_t>(c - '0' + 52);
    else if (c == '+')
      value = 62;
    else if (c == '/')
      value = 63;
    else if (c == '=')
      break;
    else if (c == '\n' || c == '\r' || c == ' ' || c == '\t')
      continue;
    else
      throw std::runtime_error("base64: unexpected character '" + std::string(1, c) + "'");
    bits = (bits << 6) | value;
    bit_count += 6;
    if (bit_count >= 8) {
      bit_count -= 8;
      bytes.push_back(static_cast<std::uint8_t>((bits >> bit_count) & 0xffu));
    }
  }
  return bytes;
}

namespace {

constexpr std::size_t kMaxMessageBytes = std::size_t{64} << 20;  // screenshots are a few MB

// A program: a regular file we may execute (a directory passes access(X_OK) too).
bool is_executable(const std::string& path) {
  struct stat info {};
  return stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode) && access(path.c_str(), X_OK) == 0;
}

std::optional<std::string> on_path(const std::string& name) {
  if (name.find('/') != std::string::npos) {
    if (is_executable(name)) return name;
    return std::nullopt;
  }
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "/usr/local/bin:/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    std::string candidate = dir;
    candidate += '/';
    candidate += name;
    if (is_executable(candidate)) return candidate;
  }
  return std::nullopt;
}

std::string shortened(const std::string& text, std::size_t limit = 200) {
  if (text.size() <= limit) return text;
  std::string out = text.substr(0, limit);
  out += "...";
  return out;
}

std::string exit_description(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "was killed by signal " + std::to_string(WTERMSIG(status));
  return "stopped (wait status " + std::to_string(status) + ")";
}

// 0.3, 30: a duration as a person writes it.
std::string seconds_text(double seconds) {
  std::ostringstream out;
  out << seconds;
  return out.str();
}

// The text of one console argument (a RemoteObject).
std::string remote_object_text(const nlohmann::json& object) {
  if (object.contains("value")) {
    const auto& value = object["value"];
    return value.is_string() ? value.get<std::string>() : value.dump();
  }
  if (object.contains("unserializableValue"))
    return object["unserializableValue"].get<std::string>();
  std::string text = object.value("description", object.value("type", std::string("?")));
  if (object.contains("preview") && object["preview"].contains("properties")) {
    // An object logged by console.*: its first properties, as the DevTools console shows them.
    const auto& preview = object["preview"];
    const bool array = preview.value("subtype", std::string()) == "array";
    text += array ? " [" : " {";
    bool first = true;
    for (const auto& property : preview["properties"]) {
      if (!first) text += ", ";
      first = false;
      if (!array) {
        text += property.value("name", std::string("?"));
        text += ": ";
      }
      text += property.value("value", property.value("type", std::string("?")));
    }
    if (preview.value("overflow", false)) text += ", ...";
    text += array ? "]" : "}";
  }
  return text;
}

std::string exception_text(const nlohmann::json& details) {
  if (details.contains("exception") && details["exception"].contains("description"))
    return details["exception"]["description"].get<std::string>();
  if (details.contains("exception") && details["exception"].contains("value"))
    return remote_object_text(details["exception"]);
  return details.value("text", std::string("unknown exception"));
}

}  // namespace

std::optional<std::string> Browser::find_chromium() {
  const char* chosen = std::getenv("FELIS_CHROMIUM");
  if (chosen != nullptr && *chosen != '\0') return on_path(chosen);
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    if (auto found = on_path(name)) return found;
  }
  return std::nullopt;
}

// [SECTION] Process: start and shutdown

Browser::Browser(BrowserOptions options) : options_(options) {
  const auto chromium = find_chromium();
  if (!chromium) {
    const char* chosen = std::getenv("FELIS_CHROMIUM");
    if (chosen != nullptr && *chosen != '\0')
      throw std::runtime_error(std::string("FELIS_CHROMIUM=") + chosen +
                               " is not an executable (nor one on PATH)");
    throw std::runtime_error(
        "no Chromium found: set FELIS_CHROMIUM or install chromium (PATH has none of chromium, "
        "chromium-browser, google-chrome)");
  }
  try {
    start(*chromium);
    // The browser's first page is not ours to drive: a page of our own, attached flat (every
    // message to it carries its sessionId).
    call("Target.setDiscoverTargets", {{"discover", true}}, true);
    target_id_ = call("Target.createTarget", {{"url", "about:blank"}}, true)
                     .at("targetId")
                     .get<std::string>();
    session_id_ = call("Target.attachToTarget", {{"targetId", target_id_}, {"flatten", true}}, true)
                      .at("sessionId")
                      .get<std::string>();
    call("Page.enable");
    call("Runtime.enable");
    call("Log.enable");
    set_viewport(options_.width, options_.height);
  } catch (...) {
    shutdown();
    throw;
  }
}

Browser::~Browser() {
  shutdown();
}

void Browser::start(const std::string& chromium) {
  std::string pattern = (std::filesystem::temp_directory_path() / "felis-chromium-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr)
    throw std::runtime_error("cannot create a profile directory for Chromium from " + pattern +
                             ": " + std::strerror(errno));
  profile_dir_ = pattern;
  stderr_path_ = profile_dir_ + "/chromium-stderr.log";

  std::vector<std::string> args = {
      chromium,
      "--headless=new",
      "--no-sandbox",
      "--disable-gpu",
      "--remote-debugging-pipe",
      "--user-data-dir=" + profile_dir_ + "/profile",
      "--no-first-run",
      "--no-default-browser-check",
      "--window-size=" + std::to_string(options_.width) + "," + std::to_string(options_.height),
      // Quiet and deterministic: no network of its own, no throttling of a page in the
      // background, no scrollbars in screenshots, sRGB colours, no shared memory limits of a
      // container.
      "--disable-background-networking",
      "--disable-background-timer-throttling",
      "--disable-backgrounding-occluded-windows",
      "--disable-renderer-backgrounding",
      "--disable-component-update",
      "--disable-default-apps",
      "--disable-extensions",
      "--disable-sync",
      "--disable-breakpad",
      "--disable-crash-reporter",
      "--disable-dev-shm-usage",
      "--disable-features=Translate,MediaRouter,OptimizationHints,DialMediaRouteProvider",
      "--metrics-recording-only",
      "--password-store=basic",
      "--use-mock-keychain",
      "--mute-audio",
      "--hide-scrollbars",
      "--force-color-profile=srgb",
      "about:blank",
  };
  const std::string exec_failed = "felis: cannot execute " + chromium + "\n";
  std::vector<char*> argv;
  for (auto& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);

  int commands[2] = {-1, -1};  // we write [1], Chromium reads fd 3
  int replies[2] = {-1, -1};   // Chromium writes fd 4, we read [0]
  if (pipe2(commands, O_CLOEXEC) != 0 || pipe2(replies, O_CLOEXEC) != 0) {
    const int error = errno;
    for (int fd : {commands[0], commands[1], replies[0], replies[1]})
      if (fd >= 0) close(fd);
    throw std::runtime_error(std::string("cannot create pipes for Chromium: ") +
                             std::strerror(error));
  }
  const pid_t pid = fork();
  if (pid < 0) {
    const int error = errno;
    for (int fd : {commands[0], commands[1], replies[0], replies[1]}) close(fd);
    throw std::runtime_error(std::string("cannot fork for Chromium: ") + std::strerror(error));
  }
  if (pid == 0) {
    // The child: only async-signal-safe calls until exec. Its own process group, so that the
    // renderer and GPU processes can be killed with it.
    setpgid(0, 0);
    // Move the pipe ends above 4 first: one of them may already be fd 3 or 4.
    const int read_end = fcntl(commands[0], F_DUPFD_CLOEXEC, 10);
    const int write_end = fcntl(replies[1], F_DUPFD_CLOEXEC, 10);
    const int null_fd = open("/dev/null", O_RDONLY | O_CLOEXEC);
    const int log_fd = open(stderr_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (read_end < 0 || write_end < 0 || null_fd < 0 || log_fd < 0) _exit(127);
    if (dup2(null_fd, 0) < 0 || dup2(log_fd, 1) < 0 || dup2(log_fd, 2) < 0 ||
        dup2(read_end, 3) < 0 || dup2(write_end, 4) < 0)
      _exit(127);
    execv(argv[0], argv.data());
    // Into the stderr log, where the parent's error message will quote it.
    if (write(2, exec_failed.data(), exec_failed.size()) < 0) _exit(127);
    _exit(127);
  }
  pid_ = pid;
  setpgid(pid, pid);  // as the child does, whichever runs first
  close(commands[0]);
  close(replies[1]);
  to_chromium_ = commands[1];
  from_chromium_ = replies[0];
  fcntl(from_chromium_, F_SETFL, fcntl(from_chromium_, F_GETFL) | O_NONBLOCK);
}

void Browser::shutdown() noexcept {
  if (pid_ > 0) {
    try {
      // A short wait for the reply: Chromium may be wedged or gone already.
      const double saved = options_.timeout_seconds;
      options_.timeout_seconds = 2;
      call("Browser.close", nlohmann::json::object(), true);
      options_.timeout_seconds = saved;
    } catch (...) {
    }
    if (!reap(5)) {
      kill(-pid_, SIGKILL);
      reap(10);
    }
  }
  for (int* fd : {&to_chromium_, &from_chromium_}) {
    if (*fd >= 0) close(*fd);
    *fd = -1;
  }
  if (!profile_dir_.empty()) {
    std::error_code ignored;
    std::filesystem::remove_all(profile_dir_, ignored);
    profile_dir_.clear();
  }
}

std::string Browser::stderr_tail() const {
  std::ifstream file(stderr_path_);
  std::deque<std::string> lines;
  std::string line;
  while (std::getline(file, line)) {
    // Without a D-Bus (a container, CI) Chromium logs dozens of these; they would hide the rest.
    if (line.find(":ERROR:dbus/") != std::string::npos) continue;
    lines.push_back(line);
    if (lines.size() > 15) lines.pop_front();
  }
  if (lines.empty()) return " (its stderr is empty)";
  std::string out = "; the last lines of its stderr:";
  for (const auto& l : lines) {
    out += "\n  ";
    out += shortened(l, 300);
  }
  return out;
}

std::optional<int> Browser::reap(double seconds) {
  if (pid_ <= 0) return std::nullopt;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(seconds));
  while (true) {
    siginfo_t info{};
    const int result = waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT);
    if (result == 0 && info.si_pid == pid_) break;
    if (result < 0 && errno != EINTR) {  // not our child any more
      pid_ = -1;
      return std::nullopt;
    }
    if (Clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // The unreaped leader still holds the group's id, so this reaches only what Chromium started.
  kill(-pid_, SIGKILL);
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  return status;
}

void Browser::chromium_ended(const std::string& how, const std::string& what) {
  ended_ = how;
  throw std::runtime_error("Chromium " + how + " while waiting for " + what + stderr_tail());
}

void Browser::chromium_died(const std::string& what) {
  const auto status = reap(5);
  chromium_ended(status ? exit_description(*status) : "closed its pipe but is still running", what);
}

// [SECTION] Transport: NUL-terminated JSON on the pipes

void Browser::send(const nlohmann::json& message) {
  const std::string method = message.value("method", std::string("?"));
  if (!ended_.empty())
    throw std::runtime_error("Chromium is not running (it " + ended_ + " earlier): cannot send " +
                             method);
  if (to_chromium_ < 0) throw std::runtime_error("Chromium is not running: cannot send " + method);
  std::string bytes = message.dump();
  bytes.push_back('\0');
  // A write to a pipe whose reader died raises SIGPIPE: blocked here (and a pending one taken)
  // so that it comes back as EPIPE instead of ending the test binary.
  sigset_t pipe_signal;
  sigset_t previous;
  sigemptyset(&pipe_signal);
  sigaddset(&pipe_signal, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_signal, &previous);
  std::size_t written = 0;
  int error = 0;
  while (written < bytes.size()) {
    const ssize_t n = write(to_chromium_, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      error = errno;
      break;
    }
    written += static_cast<std::size_t>(n);
  }
  if (error == EPIPE) {
    const timespec no_wait{};
    sigtimedwait(&pipe_signal, nullptr, &no_wait);
  }
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  if (error == EPIPE) chromium_died("the command " + method + " to be written");
  if (error != 0)
    throw std::runtime_error("cannot write " + method + " to Chromium: " + std::strerror(error));
}

nlohmann::json Browser::read_message(Clock::time_point deadline, const std::string& what) {
  while (true) {
    const auto end = buffer_.find('\0');
    if (end != std::string::npos) {
      std::string text = buffer_.substr(0, end);
      buffer_.erase(0, end + 1);
      try {
        return nlohmann::json::parse(text);
      } catch (const nlohmann::json::exception& error) {
        throw std::runtime_error("Chromium sent a message that is not JSON (" +
                                 std::string(error.what()) + ") while waiting for " + what + ": " +
                                 shortened(text));
      }
    }
    if (buffer_.size() > kMaxMessageBytes)
      throw std::runtime_error("Chromium sent a message over 64 MiB while waiting for " + what);
    const auto now = Clock::now();
    if (now >= deadline)
      throw std::runtime_error("timed out after " + seconds_text(options_.timeout_seconds) +
                               " s waiting for " + what);
    // Slices of at most 200 ms, so that an exit whose pipe stays open (a helper holding fd 4)
    // is noticed too.
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now);
    pollfd reader{from_chromium_, POLLIN, 0};
    const int ready = poll(&reader, 1, static_cast<int>(std::min<long>(left.count() + 1, 200)));
    if (ready < 0 && errno != EINTR)
      throw std::runtime_error(std::string("poll on Chromium's pipe: ") + std::strerror(errno));
    if (ready <= 0) {
      if (const auto status = reap(0)) chromium_ended(exit_description(*status), what);
      continue;
    }
    char chunk[1 << 16];
    const ssize_t n = read(from_chromium_, chunk, sizeof chunk);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n < 0)
      throw std::runtime_error(std::string("reading Chromium's pipe: ") + std::strerror(errno));
    if (n == 0) chromium_died(what);
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
}

void Browser::record_event(nlohmann::json event) {
  const std::string method = event.value("method", std::string());
  const auto& params = event.contains("params") ? event["params"] : nlohmann::json::object();
  if (method == "Runtime.consoleAPICalled") {
    std::string line = "console." + params.value("type", std::string("log")) + ":";
    for (const auto& arg : params.value("args", nlohmann::json::array())) {
      line += ' ';
      line += remote_object_text(arg);
    }
    console_.push_back(line);
  } else if (method == "Runtime.exceptionThrown") {
    console_.push_back("uncaught: " +
                       exception_text(params.value("exceptionDetails", nlohmann::json::object())));
  } else if (method == "Log.entryAdded") {
    const auto entry = params.value("entry", nlohmann::json::object());
    std::string line = "log." + entry.value("level", std::string("info")) + ": " +
                       entry.value("text", std::string());
    if (entry.contains("url")) {
      line += " (";
      line += entry["url"].get<std::string>();
      line += ')';
    }
    console_.push_back(line);
  }
  // Only the page's events are waited for; a bounded queue, in case nobody waits.
  if (event.value("sessionId", std::string()) != session_id_ || session_id_.empty()) return;
  events_.push_back(std::move(event));
  if (events_.size() > 1000) events_.pop_front();
}

nlohmann::json Browser::call(const std::string& method, const nlohmann::json& params,
                             bool browser_level) {
  const int id = next_id_++;
  nlohmann::json message = {{"id", id}, {"method", method}, {"params", params}};
  if (!browser_level) message["sessionId"] = session_id_;
  send(message);
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(options_.timeout_seconds));
  const std::string what = "the reply to " + method;
  while (true) {
    nlohmann::json reply = read_message(deadline, what);
    if (!reply.contains("id")) {
      record_event(std::move(reply));
      continue;
    }
    if (reply["id"] != id) continue;  // the late reply to a call that timed out
    if (reply.contains("error")) {
      const auto& error = reply["error"];
      std::string text = method + " failed: " + error.value("message", std::string("?"));
      if (error.contains("data")) {
        text += " (";
        text += error["data"].is_string() ? error["data"].get<std::string>() : error["data"].dump();
        text += ')';
      }
      throw std::runtime_error(text);
    }
    return reply.value("result", nlohmann::json::object());
  }
}

nlohmann::json Browser::wait_event(const std::string& method, const std::string& what) {
  for (auto it = events_.begin(); it != events_.end(); ++it) {
    if (it->value("method", std::string()) == method) {
      nlohmann::json event = std::move(*it);
      events_.erase(it);
      return event;
    }
  }
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(options_.timeout_seconds));
  while (true) {
    nlohmann::json message = read_message(deadline, what);
    if (message.contains("id")) continue;
    if (message.value("method", std::string()) == method &&
        message.value("sessionId", std::string()) == session_id_)
      return message;
    record_event(std::move(message));
  }
}

// [SECTION] Page: navigate, evaluate, screenshot, input

void Browser::navigate(const std::string& url) {
  // Load events of earlier pages must not answer for this one.
  std::erase_if(events_, [](const nlohmann::json& event) {
    return event.value("method", std::string()) == "Page.loadEventFired";
  });
  const auto result = call("Page.navigate", {{"url", url}});
  if (result.contains("errorText") && !result["errorText"].get<std::string>().empty())
    throw std::runtime_error("navigating to " + shortened(url) +
                             " failed: " + result["errorText"].get<std::string>());
  wait_event("Page.loadEventFired", "the load event of " + shortened(url));
}

nlohmann::json Browser::evaluate(const std::string& js) {
  const auto result = call(
      "Runtime.evaluate",
      {{"expression", js}, {"returnByValue", true}, {"awaitPromise", true}, {"userGesture", true}});
  if (result.contains("exceptionDetails"))
    throw std::runtime_error("JavaScript exception in evaluate(" + shortened(js) +
                             "): " + exception_text(result["exceptionDetails"]));
  const auto& value = result.value("result", nlohmann::json::object());
  if (value.contains("value")) return value["value"];
  if (value.contains("unserializableValue")) return value["unserializableValue"];
  return nullptr;
}

void Browser::wait_for(const std::string& js_condition, double timeout_seconds) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(timeout_seconds));
  std::string last_exception;
  while (true) {
    try {
      if (evaluate("!!(" + js_condition + ")") == true) return;
      last_exception.clear();
    } catch (const std::runtime_error& error) {
      if (std::string_view(error.what()).rfind("JavaScript exception", 0) != 0) throw;
      last_exception = error.what();
    }
    if (Clock::now() >= deadline) {
      std::string text = "timed out after " + seconds_text(timeout_seconds) + " s waiting for " +
                         shortened(js_condition) + " to be true";
      if (!last_exception.empty()) {
        text += "; it threw: ";
        text += last_exception;
      }
      throw std::runtime_error(text);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

std::vector<std::uint8_t> Browser::screenshot_png() {
  const auto result = call("Page.captureScreenshot", {{"format", "png"}});
  return base64_decode(result.at("data").get<std::string>());
}

void Browser::set_viewport(int width, int height) {
  call("Emulation.setDeviceMetricsOverride",
       {{"width", width}, {"height", height}, {"deviceScaleFactor", 1}, {"mobile", false}});
}

namespace {
const char* button_name(int button) {
  switch (button) {
    case 0:
      return "left";
    case 1:
      return "middle";
    case 2:
      return "right";
    default:
      throw std::invalid_argument("mouse button " + std::to_string(button) +
                                  " is not 0 (left), 1 (middle) or 2 (right)");
  }
}
// The DOM `buttons` bit of a `button`.
int button_bit(int button) {
  return button == 0 ? 1 : button == 1 ? 4 : 2;
}
}  // namespace

void Browser::dispatch_mouse(const std::string& type, double x, double y, int button,
                             int click_count) {
  nlohmann::json params = {{"type", type}, {"x", x}, {"y", y}, {"buttons", buttons_}};
  params["button"] = button < 0 ? "none" : button_name(button);
  if (click_count > 0) params["clickCount"] = click_count;
  call("Input.dispatchMouseEvent", params);
}

void Browser::mouse_move(double x, double y) {
  // A drag reports the button it holds.
  const int held = (buttons_ & 1) ? 0 : (buttons_ & 4) ? 1 : (buttons_ & 2) ? 2 : -1;
  dispatch_mouse("mouseMoved", x, y, held, 0);
}

void Browser::mouse_down(double x, double y, int button) {
  buttons_ |= button_bit(button);
  dispatch_mouse("mousePressed", x, y, button, 1);
}

void Browser::mouse_up(double x, double y, int button) {
  buttons_ &= ~button_bit(button);
  dispatch_mouse("mouseReleased", x, y, button, 1);
}

void Browser::click(double x, double y) {
  mouse_move(x, y);
  mouse_down(x, y);
  mouse_up(x, y);
}

void Browser::wheel(double x, double y, double dx, double dy) {
  call("Input.dispatchMouseEvent",
       {{"type", "mouseWheel"}, {"x", x}, {"y", y}, {"deltaX", dx}, {"deltaY", dy}});
}

void Browser::key(const std::string& key, const std::string& code, int windows_key_code,
                  int modifiers) {
  nlohmann::json params = {{"key", key},
                           {"code", code},
                           {"windowsVirtualKeyCode", windows_key_code},
                           {"nativeVirtualKeyCode", windows_key_code},
                           {"modifiers", modifiers}};
  params["type"] = "rawKeyDown";
  call("Input.dispatchKeyEvent", params);
  params["type"] = "keyUp";
  call("Input.dispatchKeyEvent", params);
}

void Browser::insert_text(const std::string& text) {
  call("Input.insertText", {{"text", text}});
}

}  // namespace felis::testing
