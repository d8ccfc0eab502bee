// Snapshots, PNG files (carrying their session) and animations.
#include "felis/ui/snapshot.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stb_image_write.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "felis/io/files.hpp"
#include "felis/io/png_text.hpp"
#include "felis/ui/plot.hpp"
#include "felis/ui/renderer.hpp"

namespace felis::ui {

void draw_frame(Renderer& renderer, const ViewModel& view, View which, DashboardState& state) {
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(viewport->Pos);
  ImGui::SetNextWindowSize(viewport->Size);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8, 8));
  // No background: the renderer clears the frame to its background colour.
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                                 ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoSavedSettings |
                                 ImGuiWindowFlags_NoBringToFrontOnFocus;
  ImGui::Begin("felis_view", nullptr, flags);
  draw_view(renderer, view, state, which, ImGui::GetContentRegionAvail());
  ImGui::End();
  ImGui::PopStyleVar();
}

Image render_snapshot(Renderer& renderer, const ViewModel& view, const SnapshotOptions& options) {
  Image image;
  for (int frame = 0; frame < 2; ++frame) {
    DashboardState state = options.state;
    renderer.new_frame();
    draw_frame(renderer, view, options.view, state);
    renderer.render();
    if (frame == 1) image = renderer.read_pixels();
    renderer.end_frame();
  }
  return image;
}

Image render_snapshot(const ViewModel& view, const SnapshotOptions& options) {
  RendererOptions renderer_options;
  renderer_options.backend.kind = BackendKind::kHeadless;
  renderer_options.backend.width = options.width;
  renderer_options.backend.height = options.height;
  Renderer renderer(renderer_options);
  return render_snapshot(renderer, view, options);
}

namespace {

void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(context);
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  out->insert(out->end(), bytes, bytes + size);
}

// An animation's frames are "frame_00000.png" …: what an earlier run left in a frame folder.
bool is_frame_name(const std::string& name) {
  return name.size() == 15 && name.rfind("frame_", 0) == 0 && name.compare(11, 4, ".png") == 0 &&
         std::all_of(name.begin() + 6, name.begin() + 11,
                     [](char c) { return c >= '0' && c <= '9'; });
}

// ffmpeg as a child process: raw frames on its standard input, the file on descriptor 3 (the
// safe writer's temporary file, opened by ffmpeg as /dev/fd/3). No shell. The child dies with us
// (PR_SET_PDEATHSIG), so a killed render leaves no ffmpeg running.
class Encoder {
 public:
  Encoder(const std::string& ffmpeg, std::vector<std::string> arguments, int output_fd) {
    // ffmpeg's messages go to a memory file, so the one line felis prints can quote them.
    messages_ = ::memfd_create("ffmpeg-messages", MFD_CLOEXEC);
    int pipe_fds[2];
    if (::pipe2(pipe_fds, O_CLOEXEC) != 0) throw std::runtime_error("cannot start ffmpeg: no pipe");
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(ffmpeg.c_str()));
    for (std::string& a : arguments) argv.push_back(a.data());
    argv.push_back(nullptr);
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ < 0) {
      ::close(pipe_fds[0]);
      ::close(pipe_fds[1]);
      throw std::runtime_error("cannot start ffmpeg: fork failed");
    }
    if (pid_ == 0) {
      // Only async-signal-safe calls between fork and exec.
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);
      ::dup2(pipe_fds[0], 0);
      // dup2 clears close-on-exec on the copy, but dup2(3, 3) does nothing: from a shell, with
      // only 0-2 open, the temporary file is 3 itself and keeps its flag.
      if (output_fd == 3) {
        ::fcntl(3, F_SETFD, 0);
      } else {
        ::dup2(output_fd, 3);
      }
      if (messages_ >= 0) ::dup2(messages_, 2);
      ::execv(ffmpeg.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(pipe_fds[0]);
    input_ = pipe_fds[1];
  }
  ~Encoder() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      finish();
    }
    if (messages_ >= 0) ::close(messages_);
  }
  Encoder(const Encoder&) = delete;
  Encoder& operator=(const Encoder&) = delete;

  bool write(const std::uint8_t* data, std::size_t size) {
    while (size > 0) {
      const ssize_t n = ::write(input_, data, size);
      if (n < 0) {
        if (errno == EINTR) continue;
        return false;  // EPIPE: ffmpeg gave up; its exit status says why
      }
      data += n;
      size -= static_cast<std::size_t>(n);
    }
    return true;
  }
  // Closes its input and waits: "" when ffmpeg succeeded, else what happened.
  std::string finish() {
    if (input_ >= 0) ::close(input_);
    input_ = -1;
    if (pid_ <= 0) return {};
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return {};
    std::string what = "ffmpeg failed";
    if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
      what = "ffmpeg could not be started";
    } else if (WIFEXITED(status)) {
      what = "ffmpeg exited with status " + std::to_string(WEXITSTATUS(status));
    } else if (WIFSIGNALED(status)) {
      what = "ffmpeg was killed by signal " + std::to_string(WTERMSIG(status));
    }
    const std::string said = last_message();
    return said.empty() ? what : what + " (" + said + ")";
  }

 private:
  // The last non-empty line ffmpeg printed, at most 160 characters.
  std::string last_message() const {
    if (messages_ < 0) return {};
    std::string text;
    char buffer[4096];
    ssize_t n = 0;
    ::lseek(messages_, 0, SEEK_SET);
    while ((n = ::read(messages_, buffer, sizeof buffer)) > 0 && text.size() < (1 << 16)) {
      text.append(buffer, static_cast<std::size_t>(n));
    }
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
    const std::size_t start = text.find_last_of('\n');
    std::string line = start == std::string::npos ? text : text.substr(start + 1);
    if (line.size() > 160) line = line.substr(0, 160) + "…";
    return line;
  }

  pid_t pid_ = -1;
  int input_ = -1;
  int messages_ = -1;
};

}  // namespace

namespace {

// The image as stb encodes it, then `chunk` (a complete PNG chunk, or empty) after its IHDR: an
// animation's frames share one compressed session chunk.
std::vector<std::uint8_t> encode_png_with_chunk(const Image& image, std::string_view chunk) {
  if (image.empty() ||
      image.rgba.size() != static_cast<std::size_t>(image.width) * image.height * 4) {
    throw std::runtime_error("cannot encode an empty or inconsistent image as PNG");
  }
  std::vector<std::uint8_t> bytes;
  if (stbi_write_png_to_func(&append_bytes, &bytes, image.width, image.height, 4, image.rgba.data(),
                             image.width * 4) == 0) {
    throw std::runtime_error("PNG encoding failed");
  }
  if (chunk.empty()) return bytes;
  const std::string with_chunk = io::insert_png_chunk(
      std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), chunk);
  return {with_chunk.begin(), with_chunk.end()};
}

std::string session_chunk(std::string_view session) {
  return session.empty() ? std::string() : io::png_text_chunk(io::kSessionPngKeyword, session);
}

void write_png_bytes(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes,
                     const io::Inputs& inputs) {
  io::write_file(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
                 inputs);
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Image& image, std::string_view session) {
  return encode_png_with_chunk(image, session_chunk(session));
}

void write_png(const std::filesystem::path& path, const Image& image, const io::Inputs& inputs,
               std::string_view session) {
  write_png_bytes(path, encode_png(image, session), inputs);
}

void write_plot_png(const std::filesystem::path& path, const PlotSpec& spec,
                    const io::Inputs& inputs, std::string_view session) {
  RendererOptions options;
  options.backend.kind = BackendKind::kHeadless;
  options.backend.width = kPlotPngWidth;
  options.backend.height = kPlotPngHeight;
  options.msaa_samples = 0;
  Renderer renderer(options);
  PlotState state;
  Image image;
  for (int frame = 0; frame < 2; ++frame) {  // auto-sized items settle on the second frame
    renderer.new_frame();
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImGui::GetIO().DisplaySize);
    ImGui::Begin(
        "study", nullptr,
        ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings);
    draw_plot("study", spec, state, ImGui::GetContentRegionAvail());
    ImGui::End();
    renderer.render();
    image = renderer.read_pixels();
    renderer.end_frame();
  }
  write_png(path, image, inputs, session);
}

AnimationFormat animation_format(const std::filesystem::path& out) {
  const std::string ext = out.extension().string();
  if (ext == ".gif" || ext == ".GIF") return AnimationFormat::kGif;
  if (ext == ".mp4" || ext == ".MP4") return AnimationFormat::kMp4;
  return AnimationFormat::kFrames;
}

std::string find_ffmpeg() {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return {};
  std::stringstream dirs(path);
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const std::filesystem::path candidate = std::filesystem::path(dir) / "ffmpeg";
    if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return {};
}

int animation_frame_count(double duration, double fps) {
  if (!(fps > 0.0) || !std::isfinite(fps) || fps > 1000.0) {
    throw std::invalid_argument("fps must be in (0, 1000], got " + std::to_string(fps));
  }
  // Counted in double first: T·fps of a long motion does not fit an int.
  const double frames = std::floor(duration * fps + 1e-9) + 1.0;
  if (!(frames <= kMaxAnimationFrames)) {
    char message[160];
    std::snprintf(message, sizeof(message),
                  "%g s of motion at %g fps is %.0f frames, more than the limit of %d", duration,
                  fps, frames, kMaxAnimationFrames);
    throw std::invalid_argument(message);
  }
  return static_cast<int>(frames);
}

void check_animation_output(const std::filesystem::path& out, const io::Inputs& inputs) {
  if (animation_format(out) == AnimationFormat::kFrames) {
    io::AtomicFolder::check(out, &is_frame_name);
  } else {
    io::check_output(out, inputs);
  }
}

int write_animation(Renderer& renderer, const ViewModel& view, const AnimationOptions& options,
                    const std::filesystem::path& out, const io::Inputs& inputs,
                    const std::function<bool(int, int)>& progress) {
  const int frames = animation_frame_count(view.end_time(), options.fps);
  const AnimationFormat format = animation_format(out);
  auto frame_at = [&](int k) {
    SnapshotOptions snapshot = options.snapshot;
    snapshot.state.time = std::min(k / options.fps, view.end_time());
    snapshot.state.ghosts = 0;
    return render_snapshot(renderer, view, snapshot);
  };

  if (format == AnimationFormat::kFrames) {
    // Written into a new folder that replaces the old one whole at the end.
    io::AtomicFolder folder(out, &is_frame_name);
    const std::string chunk = session_chunk(options.session);  // compressed once for all frames
    for (int k = 0; k < frames; ++k) {
      char name[32];
      std::snprintf(name, sizeof(name), "frame_%05d.png", k);
      try {
        write_png_bytes(folder.temporary_path() / name, encode_png_with_chunk(frame_at(k), chunk),
                        {});
      } catch (const SessionError& e) {
        throw SessionError(out.string(), "", e.message());  // the folder the user named
      }
      if (progress && !progress(k + 1, frames)) return k + 1;
    }
    folder.commit();
    return frames;
  }

  const std::string ffmpeg = find_ffmpeg();
  if (ffmpeg.empty()) {
    throw SessionError(out.string(), "",
                       "writing it needs ffmpeg, which is not on PATH: install it (Debian package "
                       "ffmpeg), or give a directory to -o to get PNG frames");
  }
  io::AtomicFile file(out, inputs);
  const int w = renderer.backend().width();
  const int h = renderer.backend().height();
  char fps_text[32];
  std::snprintf(fps_text, sizeof(fps_text), "%.6g", options.fps);
  std::vector<std::string> arguments = {"-nostdin",
                                        "-hide_banner",
                                        "-loglevel",
                                        "error",
                                        "-y",
                                        "-f",
                                        "rawvideo",
                                        "-pix_fmt",
                                        "rgba",
                                        "-s",
                                        std::to_string(w) + "x" + std::to_string(h),
                                        "-r",
                                        fps_text,
                                        "-i",
                                        "pipe:0"};
  if (format == AnimationFormat::kGif) {
    for (const char* a :
         {"-vf", "split[a][b];[a]palettegen=stats_mode=full[p];[b][p]paletteuse=dither=sierra2_4a",
          "-loop", "0", "-f", "gif"}) {
      arguments.emplace_back(a);
    }
  } else {
    for (const char* a : {"-vf", "scale=trunc(iw/2)*2:trunc(ih/2)*2", "-c:v", "libx264", "-pix_fmt",
                          "yuv420p", "-crf", "20", "-movflags", "+faststart", "-f", "mp4"}) {
      arguments.emplace_back(a);
    }
  }
  arguments.emplace_back("file:/dev/fd/3");
  // -nostdin keeps ffmpeg from reading keys; raw frames arrive through pipe:0 all the same.
  Encoder encoder(ffmpeg, std::move(arguments), file.fd());
  bool written = true;
  for (int k = 0; k < frames && written; ++k) {
    const Image image = frame_at(k);
    written = encoder.write(image.rgba.data(), image.rgba.size());
    if (progress && !progress(k + 1, frames)) return k + 1;
  }
  const std::string failure = encoder.finish();
  if (!failure.empty() || !written) {
    throw SessionError(
        out.string(), "",
        "cannot write: " +
            (failure.empty() ? std::string("ffmpeg stopped reading frames") : failure) +
            "; nothing written");
  }
  file.commit();
  return frames;
}

}  // namespace felis::ui
