// The error a user can act on: bad input, a file that cannot be read or written as asked, a full
// disk. The felis command answers it with one line on stderr and exit code 2.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace felis {

// Where (source: a file name or an option; path: a JSON pointer such as "/problem/x0/3", empty for
// the whole document) and what. what() reads "<source>: <path>: <message>" with the empty parts
// left out, on one line: control characters from the input are escaped (printable() below) in
// what() and message().
class SessionError : public std::runtime_error {
 public:
  SessionError(std::string source, std::string path, std::string message);

  [[nodiscard]] const std::string& source() const { return source_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const std::string& message() const { return message_; }

 private:
  std::string source_;
  std::string path_;
  std::string message_;
};

// text with its control characters escaped as JSON escapes them ("\n", "\u001f"): a key, value
// or file name quoted in a message keeps the message on one line.
std::string printable(std::string_view text);

// At most this many characters (code points) of a key, a value or a pointer token are quoted in a
// message, then "…": a 10 MB key must not make a 20 MB message.
inline constexpr std::size_t kMaxQuotedChars = 60;
// text cut after max_chars code points, with "…" appended when something was cut.
std::string shortened(std::string_view text, std::size_t max_chars = kMaxQuotedChars);

}  // namespace felis
