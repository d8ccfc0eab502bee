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

namespace {

std::string join_error(const std::string& source, const std::string& path,
                       const std::string& message) {
  std::string text;
  if (!source.empty()) text += source + ": ";
  if (!path.empty()) text += path + ": ";
  return text + message;
}

}  // namespace

// What the user reads is one line whatever the input held: control characters of a key, a value
// or a file name are shown escaped. path() stays the exact pointer.
SessionError::SessionError(std::string source, std::string path, std::string message)
    : std::runtime_error(join_error(printable(source), printable(path), printable(message))),
      source_(std::move(source)),
      path_(std::move(path)),
      message_(printable(message)) {}

}  // namespace felis
