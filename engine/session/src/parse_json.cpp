// The one JSON parser every Felis file is read with (parse_json), and the small helpers of the
// library's JSON reader.
#include <algorithm>
#include <cstdio>
#include <functional>
#include <set>
#include <vector>

#include "json_reader.hpp"

namespace felis {

namespace detail {

// A JSON value as a short quote for an error message.
std::string quote(const Json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return text;
}

// nlohmann reads "-0" as a signed integer 0: it is the seed 0 like "0", not a negative number.
bool is_non_negative_integer(const Json& value) {
  return value.is_number_unsigned() ||
         (value.is_number_integer() && value.get<std::int64_t>() == 0);
}

// 1-based line and column of a byte offset.
std::pair<std::size_t, std::size_t> line_and_column(std::string_view text, std::size_t offset) {
  std::size_t line = 1;
  std::size_t column = 1;
  for (std::size_t i = 0; i < std::min(offset, text.size()); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

}  // namespace detail

std::string json_pointer_token(std::string_view token) {
  std::string out;
  for (char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

namespace {

using detail::line_and_column;
using detail::Reader;

// "invalid JSON at line 3, column 7: <nlohmann's reason>".
std::string describe_parse_error(std::string_view text, const Json::parse_error& e) {
  const auto [line, column] = line_and_column(text, e.byte > 0 ? e.byte - 1 : 0);
  std::string reason = e.what();
  const std::size_t at = reason.find("column ");
  const std::size_t colon = at == std::string::npos ? std::string::npos : reason.find(": ", at);
  if (colon != std::string::npos) {
    reason = reason.substr(colon + 2);
  } else if (const std::size_t bracket = reason.find("] "); bracket != std::string::npos) {
    reason = reason.substr(bracket + 2);
  }
  // nlohmann quotes the whole token it was reading ("last read: '<a 10 MB string>'").
  constexpr std::string_view kLastRead = "last read: '";
  if (const std::size_t from = reason.find(kLastRead); from != std::string::npos) {
    const std::size_t start = from + kLastRead.size();
    const std::size_t end = reason.rfind('\'');
    if (end != std::string::npos && end >= start) {
      reason = reason.substr(0, start) + shortened(reason.substr(start, end - start)) +
               reason.substr(end);
    }
  }
  return "invalid JSON at line " + std::to_string(line) + ", column " + std::to_string(column) +
         ": " + reason;
}

// Refuses nesting deeper than kMaxJsonDepth before nlohmann builds the document: nlohmann parses
// without recursion, but dumping, copying and comparing the document recurse once per level.
void check_depth(std::string_view text, const Reader& reader) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;  // the escaped character cannot end the string
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) {
        const auto [line, column] = line_and_column(text, i);
        reader.fail("", "invalid JSON at line " + std::to_string(line) + ", column " +
                            std::to_string(column) + ": nested deeper than " +
                            std::to_string(kMaxJsonDepth) + " arrays and objects");
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

// A parser callback that notes the first key repeated within one object (nlohmann would keep the
// last value silently) and its JSON pointer.
struct DuplicateKeyFinder {
  struct Frame {
    bool object = false;
    std::set<std::string> keys;
    std::string key;        // object: the key whose value is being read
    std::size_t index = 0;  // array: the element being read
  };
  std::vector<Frame> stack;
  bool found = false;
  std::string path;
  std::string key;

  bool operator()(int /*depth*/, nlohmann::json::parse_event_t event, Json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        stack.push_back(Frame{event == Event::object_start, {}, {}, 0});
        break;
      case Event::key: {
        Frame& frame = stack.back();
        const std::string& name = parsed.get_ref<const std::string&>();
        if (!frame.keys.insert(name).second && !found) {
          found = true;
          key = name;
          // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) of "/" + a string here.
          for (std::size_t i = 0; i + 1 < stack.size(); ++i) {
            path += '/';
            path += stack[i].object ? json_pointer_token(stack[i].key)
                                    : std::to_string(stack[i].index);
          }
          path += '/';
          path += json_pointer_token(name);
        }
        frame.key = name;
        break;
      }
      case Event::object_end:
      case Event::array_end:
        stack.pop_back();
        element_done();
        break;
      case Event::value:
        element_done();
        break;
    }
    return true;
  }

  void element_done() {
    if (!stack.empty() && !stack.back().object) ++stack.back().index;
  }
};

// The JSON pointer of the first string equal to `wanted`, or empty.
std::string find_string(const Json& node, const std::string& wanted, const std::string& pointer) {
  if (node.is_string() && node.get_ref<const std::string&>() == wanted) return pointer;
  if (node.is_array()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      std::string found = find_string(node[i], wanted, pointer + "/" + std::to_string(i));
      if (!found.empty()) return found;
    }
  } else if (node.is_object()) {
    for (auto it = node.cbegin(); it != node.cend(); ++it) {
      std::string found =
          find_string(it.value(), wanted, pointer + "/" + json_pointer_token(it.key()));
      if (!found.empty()) return found;
    }
  }
  return {};
}

// nlohmann rejects a number too large for a double ("1e999") without saying where. Put a marker
// string in its place and parse again: the marker's JSON pointer is where the bad number is.
[[noreturn]] void fail_overflow(std::string_view text, const Json::out_of_range& e,
                                const Reader& reader) {
  const std::string what = e.what();
  const std::size_t open = what.find('\'');
  const std::size_t close = open == std::string::npos ? open : what.find('\'', open + 1);
  if (close != std::string::npos && close > open + 1) {
    const std::string literal = what.substr(open + 1, close - open - 1);
    std::size_t at = text.find(literal);
    while (at != std::string_view::npos) {
      const bool starts =
          at == 0 || std::string_view(",:[ \t\r\n").find(text[at - 1]) != std::string_view::npos;
      if (starts) break;
      at = text.find(literal, at + 1);
    }
    if (at != std::string_view::npos) {
      constexpr std::string_view kMarker = "\"felis-non-finite-number\"";
      std::string marked(text);
      marked.replace(at, literal.size(), kMarker);
      try {
        const std::string path = find_string(Json::parse(marked), "felis-non-finite-number", "");
        if (!path.empty()) reader.fail(path, "expected a finite number, got " + shortened(literal));
      } catch (const Json::exception&) {
        // Another problem further on: report this one by its position below.
      }
      const auto [line, column] = line_and_column(text, at);
      reader.fail("", "invalid JSON at line " + std::to_string(line) + ", column " +
                          std::to_string(column) + ": " + shortened(literal) +
                          " is not a finite number");
    }
  }
  reader.fail("", "invalid JSON: " + what);
}

}  // namespace

Json parse_json(std::string_view text, const std::string& source_name) {
  const Reader reader(source_name);
  // nlohmann stops reading at a NUL byte, so "{...}\0anything" would load: refuse it here.
  if (const std::size_t nul = text.find('\0'); nul != std::string_view::npos) {
    const auto [line, column] = line_and_column(text, nul);
    reader.fail("", "invalid JSON at line " + std::to_string(line) + ", column " +
                        std::to_string(column) + ": a NUL byte (a binary or damaged file)");
  }
  check_depth(text, reader);
  Json doc;
  DuplicateKeyFinder duplicates;
  try {
    doc = Json::parse(text.begin(), text.end(), std::ref(duplicates));
  } catch (const Json::parse_error& e) {
    reader.fail("", describe_parse_error(text, e));
  } catch (const Json::out_of_range& e) {
    fail_overflow(text, e, reader);
  }
  if (duplicates.found) {
    reader.fail(duplicates.path, "duplicate key \"" + shortened(duplicates.key) +
                                     "\": a key may appear only once in an object");
  }
  return doc;
}

}  // namespace felis
