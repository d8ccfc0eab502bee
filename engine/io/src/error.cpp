// SessionError and the escaping that keeps every message on one line.
#include "felis/io/error.hpp"

namespace felis {

std::string printable(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (byte < 0x20 || byte == 0x7f) {
      out += "\\u00";
      out += kHex[byte >> 4];
      out += kHex[byte & 0xf];
    } else {
      out += c;
    }
  }
  return out;
}

std::string shortened(std::string_view text, std::size_t max_chars) {
  std::size_t chars = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    // A UTF-8 continuation byte (10xxxxxx) belongs to the code point before it.
    if ((static_cast<unsigned char>(text[i]) & 0xC0) == 0x80) continue;
    if (chars++ == max_chars) return std::string(text.substr(0, i)) + "…";
  }
  return std::string(text);
}

namespace {

// The longest message a SessionError shows (the longest written one is under 200 characters): a
// message that quotes input without shortening it still stays one short line.
constexpr std::size_t kMaxMessageChars = 400;
// The longest file name or option shown: a 6,000-character path stays a readable line.
constexpr std::size_t kMaxSourceChars = 200;

// A JSON pointer for reading: every token shortened, so a 10 MB key shows as 60 characters.
std::string readable_pointer(std::string_view path) {
  std::string out;
  std::size_t start = 0;
  while (start <= path.size()) {
    const std::size_t slash = path.find('/', start);
    const std::size_t end = slash == std::string_view::npos ? path.size() : slash;
    out += shortened(path.substr(start, end - start));
    if (slash == std::string_view::npos) break;
    out += '/';
    start = slash + 1;
  }
  return out;
}

std::string join_error(const std::string& source, const std::string& path,
                       const std::string& message) {
  std::string text;
  if (!source.empty()) text += source + ": ";
  if (!path.empty()) text += path + ": ";
  return text + message;
}

}  // namespace

// What the user reads is one short line whatever the input held: control characters of a key, a
// value or a file name are shown escaped, long pointer tokens and messages shortened. path() stays
// the exact pointer.
SessionError::SessionError(std::string source, std::string path, std::string message)
    : std::runtime_error(join_error(printable(shortened(source, kMaxSourceChars)),
                                    printable(readable_pointer(path)),
                                    printable(shortened(message, kMaxMessageChars)))),
      source_(std::move(source)),
      path_(std::move(path)),
      message_(printable(shortened(message, kMaxMessageChars))) {}

}  // namespace felis
