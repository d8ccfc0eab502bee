// Snapshots, PNG files and animations.
#include "felis/ui/snapshot.hpp"

#include <stb_image_write.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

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

std::filesystem::path temporary_beside(const std::filesystem::path& path) {
  std::filesystem::path tmp = path;
  std::string name = ".";
  name += path.filename().string();
  name += ".tmp";
  name += std::to_string(getpid());
  name += path.extension().string();
  tmp.replace_filename(name);
  return tmp;
}

void write_atomically(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  const std::filesystem::path tmp = temporary_beside(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw std::runtime_error("cannot write " + path.string() + ": cannot create " + tmp.string());
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      throw std::runtime_error("cannot write " + path.string() + ": write failed (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path.string() + ": " + ec.message());
  }
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'') {
      q += "'\\''";
    } else {
      q += c;
    }
  }
  return q + "'";
}

}  // namespace

std::vector<std::uint8_t> encode_png(const Image& image) {
  if (image.empty() ||
      image.rgba.size() != static_cast<std::size_t>(image.width) * image.height * 4) {
    throw std::runtime_error("cannot encode an empty or inconsistent image as PNG");
  }
  std::vector<std::uint8_t> bytes;
  if (stbi_write_png_to_func(&append_bytes, &bytes, image.width, image.height, 4, image.rgba.data(),
                             image.width * 4) == 0) {
    throw std::runtime_error("PNG encoding failed");
  }
  return bytes;
}

void write_png(const std::filesystem::path& path, const Image& image) {
  write_atomically(path, encode_png(image));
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

int write_animation(Renderer& renderer, const ViewModel& view, const AnimationOptions& options,
                    const std::filesystem::path& out,
                    const std::function<void(int, int)>& progress) {
  const int frames = animation_frame_count(view.end_time(), options.fps);
  const AnimationFormat format = animation_format(out);
  auto frame_at = [&](int k) {
    SnapshotOptions snapshot = options.snapshot;
    snapshot.state.time = std::min(k / options.fps, view.end_time());
    snapshot.state.ghosts = 0;
    return render_snapshot(renderer, view, snapshot);
  };

  if (format == AnimationFormat::kFrames) {
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (!std::filesystem::is_directory(out)) {
      throw std::runtime_error("cannot create the frame directory " + out.string() +
                               (ec ? ": " + ec.message() : std::string()));
    }
    for (int k = 0; k < frames; ++k) {
      char name[32];
      std::snprintf(name, sizeof(name), "frame_%05d.png", k);
      write_png(out / name, frame_at(k));
      if (progress) progress(k + 1, frames);
    }
    return frames;
  }

  const std::string ffmpeg = find_ffmpeg();
  if (ffmpeg.empty()) {
    throw std::runtime_error("writing " + out.string() +
                             " needs ffmpeg, which is not on PATH: install it (Debian package "
                             "ffmpeg), or give a directory to -o to get PNG frames");
  }
  const std::filesystem::path tmp = temporary_beside(out);
  const int w = renderer.backend().width();
  const int h = renderer.backend().height();
  char fps_text[32];
  std::snprintf(fps_text, sizeof(fps_text), "%.6g", options.fps);
  std::string command = shell_quote(ffmpeg) + " -hide_banner -loglevel error -y -f rawvideo" +
                        " -pix_fmt rgba -s " + std::to_string(w) + "x" + std::to_string(h) +
                        " -r " + fps_text + " -i -";
  if (format == AnimationFormat::kGif) {
    command +=
        " -vf 'split[a][b];[a]palettegen=stats_mode=full[p];[b][p]paletteuse=dither=sierra2_4a'"
        " -loop 0 -f gif ";
  } else {
    command +=
        " -vf 'scale=trunc(iw/2)*2:trunc(ih/2)*2' -c:v libx264 -pix_fmt yuv420p -crf 20"
        " -movflags +faststart -f mp4 ";
  }
  command += shell_quote(tmp.string());
  FILE* pipe = popen(command.c_str(), "w");
  if (pipe == nullptr) throw std::runtime_error("cannot start ffmpeg (" + ffmpeg + ")");
  bool written = true;
  for (int k = 0; k < frames && written; ++k) {
    const Image image = frame_at(k);
    written = std::fwrite(image.rgba.data(), 1, image.rgba.size(), pipe) == image.rgba.size();
    if (progress) progress(k + 1, frames);
  }
  const int status = pclose(pipe);
  std::error_code ec;
  if (!written || status != 0) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("ffmpeg failed to write " + out.string() + " (exit status " +
                             std::to_string(status) + ")");
  }
  std::filesystem::rename(tmp, out, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error("cannot write " + out.string() + ": " + ec.message());
  }
  return frames;
}

}  // namespace felis::ui
