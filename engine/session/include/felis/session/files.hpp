// Sessions on disk: reading one from its file (JSON, or a PNG that carries it) with a cap, and
// saving one through the one safe writer (felis/io/files.hpp).
#pragma once

#include <filesystem>
#include <string>

#include "felis/io/files.hpp"
#include "felis/session/session.hpp"

namespace felis {

// A session file: its JSON, or a PNG carrying it (session_text), read with io::kMaxSessionBytes
// as the cap on the file and on the session inflated from a PNG.
Session load_session(const std::filesystem::path& path);

// The session's JSON a file's bytes hold: the bytes themselves, or, for a PNG (told by its
// signature, not its name), the text of its "felis-session" iTXt chunk (felis/io/png_text.hpp),
// inflated at most to io::kMaxSessionBytes. Throws SessionError(source_name, "", …) for a PNG
// that carries no session, is truncated or damaged, or holds a session over the cap.
std::string session_text(std::string file_bytes, const std::string& source_name);

// Writes the session through the one safe writer: a temporary file in the same folder, fsync,
// rename over path — never over a link, a device, a FIFO, a folder or one of `inputs`. On any
// failure the old file is untouched, the temporary file removed, and a SessionError thrown. A
// session larger than io::kMaxSessionBytes (which no read would accept) is not written.
void save_session_atomic(const Session& session, const std::filesystem::path& path,
                         const io::Inputs& inputs = {});
// The same as a new file, never over one: `first` or NAME-2.json, NAME-3.json … beside it
// (io::write_new_file). Returns the name it took.
std::filesystem::path save_new_session(const Session& session, const std::filesystem::path& first);
// What save_session_atomic refuses beyond the safe writer's rules, for a check before a long run:
// a PNG at path (a picture opened as a session is never replaced by its JSON). Throws
// SessionError(path, "", "cannot write: …").
void check_session_output(const std::filesystem::path& path);

}  // namespace felis
