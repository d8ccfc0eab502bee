// Text inside PNG files: how a picture Felis writes carries its session (issue 12). One iTXt
// chunk (PNG 1.2, §4.2.3.3) under a keyword holds the text zlib-compressed; the reader walks the
// chunks, checks each CRC and inflates that one chunk with a cap. Plain C++ and zlib: no JSON, no
// image decoding (the pixels are stb's or libpng's business), so the session library can read a
// PNG without the UI and the UI can write one without JSON.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace felis::io {

// The eight bytes every PNG starts with.
inline constexpr std::string_view kPngSignature{"\x89PNG\r\n\x1a\n", 8};
// The keyword of the chunk that holds a session ("felis-session", like the session's "format").
inline constexpr std::string_view kSessionPngKeyword = "felis-session";

// True when bytes start with the PNG signature: a PNG is told by its content, not its name.
bool is_png(std::string_view bytes);
// True when path names a regular file that starts with the PNG signature (reads 8 bytes; never
// opens a FIFO or a device, never follows a link at path).
bool is_png_file(const std::filesystem::path& path);

// A complete iTXt chunk (length, type, data, CRC) holding text under keyword (1-79 Latin-1
// characters, no NUL), compressed with zlib, with no language tag and no translated keyword.
// Throws std::invalid_argument for a bad keyword or text longer than a chunk may be (2^31 − 1).
std::string png_text_chunk(std::string_view keyword, std::string_view text);

// png with chunk inserted right after its IHDR (so a reader that stops at the image data still
// finds it). Throws std::invalid_argument when png does not start with a signature and IHDR.
std::string insert_png_chunk(std::string_view png, std::string_view chunk);

// The text of the iTXt chunk under keyword, or nullopt when the PNG has none. The whole file is
// checked first: every chunk's length and CRC, IHDR first, IEND last. The text is inflated at
// most to max_text_bytes (a small chunk that inflates past it, a zip bomb, is refused after
// max_text_bytes, never inflated whole). Throws SessionError(source, "", …) for a truncated or
// damaged PNG, a damaged chunk, text over the cap, or the keyword on more than one chunk.
std::optional<std::string> find_png_text(std::string_view png, std::string_view keyword,
                                         std::size_t max_text_bytes, const std::string& source);

}  // namespace felis::io
