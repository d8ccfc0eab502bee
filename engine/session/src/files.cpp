// Sessions on disk: read with a cap (from JSON or from the PNG that carries one), written through
// the one safe writer.
#include "felis/session/files.hpp"

#include "felis/io/png_text.hpp"
#include "felis/session/format.hpp"

namespace felis {

std::string session_text(std::string file_bytes, const std::string& source_name) {
  if (!io::is_png(file_bytes)) return file_bytes;
  std::optional<std::string> text =
      io::find_png_text(file_bytes, io::kSessionPngKeyword, io::kMaxSessionBytes, source_name);
  if (!text) {
    throw SessionError(source_name, "",
                       "this PNG carries no Felis session (felis render, the workbench's "
                       "snapshots and study plots write one, in an iTXt chunk \"" +
                           std::string(io::kSessionPngKeyword) + "\")");
  }
  return std::move(*text);
}

Session load_session(const std::filesystem::path& path) {
  const std::string source = path.string();
  return parse_session(
      session_text(io::read_file(path, io::kMaxSessionBytes, "a session").text, source), source);
}

void check_session_output(const std::filesystem::path& path) {
  if (io::is_png_file(path)) {
    throw SessionError(path.string(), "",
                       "cannot write: is a PNG picture, and a session is written as JSON: write "
                       "it to another file (NAME.json)");
  }
}

namespace {

// The session's text, refused when no read would accept it.
std::string session_text_to_write(const Session& session, const std::filesystem::path& path) {
  const std::string text = dump_session(session);
  // The dump can outgrow what it was read from (control characters escaped as \u0001, ", "
  // between a ui array's values) or the cap altogether (a stored swarm of 3000 particles in 2997
  // dimensions is 517 MiB): a session no read accepts would be lost work, so none is written.
  if (text.size() > io::kMaxSessionBytes) {
    throw SessionError(path.string(), "",
                       "cannot write: the session would be " + std::to_string(text.size() >> 20) +
                           " MiB, more than " + std::to_string(io::kMaxSessionBytes >> 20) +
                           " MiB, the most a session may hold; nothing written");
  }
  return text;
}

}  // namespace

void save_session_atomic(const Session& session, const std::filesystem::path& path,
                         const io::Inputs& inputs) {
  check_session_output(path);
  io::write_file(path, session_text_to_write(session, path), inputs);
}

std::filesystem::path save_new_session(const Session& session, const std::filesystem::path& first) {
  check_session_output(first);
  return io::write_new_file(first, session_text_to_write(session, first));
}

}  // namespace felis
