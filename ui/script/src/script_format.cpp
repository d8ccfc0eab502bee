// Reading workbench scripts: every problem named by the action's JSON pointer.
#include "felis/workbench/script_format.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>

#include "felis/io/files.hpp"
#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"

namespace felis::workbench {

namespace {

const char* const kActionNames[] = {"set",      "click", "drag_knot", "wait", "wait_iterations",
                                    "snapshot", "save",  "frames",    "key"};

[[noreturn]] void script_error(const std::string& source, const std::string& where,
                               const std::string& message) {
  throw SessionError(source, where, message);
}

// The text a person would type for a JSON value.
std::string typed_text(const Json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_boolean()) return value.get<bool>() ? "true" : "false";
  if (value.is_null()) return "off";
  if (value.is_number_float()) return format_value(value.get<double>());
  return value.dump();
}

// A relative path inside the output directory with the given extension.
std::string output_name(const Json& node, const std::string& extension, const std::string& source,
                        const std::string& where) {
  if (!node.is_string() || node.get<std::string>().empty()) {
    script_error(source, where, "expected a file name ending in " + extension);
  }
  const std::string name = node.get<std::string>();
  // The run lists what it wrote one file a line, and messages are one line.
  if (std::any_of(name.begin(), name.end(),
                  [](unsigned char c) { return c < 0x20 || c == 0x7f; })) {
    script_error(source, where, "a file name may not hold control characters (line breaks, tabs)");
  }
  const std::filesystem::path path(name);
  if (path.is_absolute() ||
      std::any_of(path.begin(), path.end(), [](const auto& part) { return part == ".."; })) {
    script_error(source, where,
                 "\"" + shortened(name) + "\" must be a file name inside the --out directory");
  }
  if (path.extension() != extension) {
    script_error(source, where, "\"" + shortened(name) + "\" must end in " + extension);
  }
  return name;
}

int key_index(const std::string& name) {
  if (name.size() == 1 && std::isalnum(static_cast<unsigned char>(name[0]))) {
    return std::toupper(static_cast<unsigned char>(name[0]));  // a letter or a digit
  }
  const std::pair<const char*, int> named[] = {
      {"space", keys::kSpace},   {"escape", keys::kEscape}, {"esc", keys::kEscape},
      {"enter", keys::kEnter},   {"tab", keys::kTab},       {"backspace", keys::kBackspace},
      {"delete", keys::kDelete}, {"left", keys::kLeft},     {"right", keys::kRight},
      {"up", keys::kUp},         {"down", keys::kDown},     {"home", keys::kHome},
      {"end", keys::kEnd},       {"f1", keys::kF1},         {"f5", keys::kF5},
      {"=", keys::kEqual},       {"equal", keys::kEqual},   {"-", keys::kMinus},
      {"minus", keys::kMinus}};
  for (const auto& [text, index] : named) {
    if (name == text) return index;
  }
  return -1;
}

ScriptAction parse_action(const Json& node, std::size_t index, const std::string& source) {
  const std::string at = "/" + std::to_string(index);
  if (!node.is_object() || node.empty()) {
    script_error(source, at, "expected an action object such as {\"click\": \"Optimise\"}");
  }
  std::string verb;
  for (const char* name : kActionNames) {
    if (node.contains(name)) {
      if (!verb.empty()) {
        script_error(source, at,
                     "one action per object, got both \"" + verb + "\" and \"" + name + "\"");
      }
      verb = name;
    }
  }
  if (verb.empty()) {
    std::string known;
    for (const char* name : kActionNames) known += std::string(known.empty() ? "" : ", ") + name;
    script_error(
        source, at,
        "unknown action \"" + shortened(node.begin().key()) + "\" (actions: " + known + ")");
  }
  for (const auto& [key, value] : node.items()) {
    if (key != verb && !(verb == "set" && key == "value")) {
      script_error(source, at + "/" + json_pointer_token(key),
                   "unexpected field in a \"" + verb + "\" action");
    }
  }
  ScriptAction a;
  a.where = at + "/" + verb;
  const Json& arg = node[verb];
  if (verb == "set") {
    a.kind = ActionKind::kSet;
    if (!arg.is_string()) script_error(source, a.where, "expected a parameter key");
    a.name = arg.get<std::string>();
    const Parameter* p = find_parameter(a.name);
    if (p == nullptr) {
      std::vector<std::string> keys;
      for (const Parameter& q : parameters()) keys.push_back(q.key);
      const std::string near = nearest_key(a.name, keys);
      script_error(source, a.where,
                   "unknown parameter '" + shortened(a.name) + "'" +
                       (near.empty() ? std::string(" (felis parameters lists them)")
                                     : " (did you mean '" + near + "'?)"));
    }
    if (!node.contains("value")) script_error(source, at, "\"set\" needs a \"value\"");
    a.text = typed_text(node["value"]);
    try {
      a.value = parse_parameter_text(*p, a.text);
    } catch (const SessionError& e) {
      script_error(source, at + "/value", e.message());
    }
  } else if (verb == "click") {
    a.kind = ActionKind::kClick;
    if (!arg.is_string() || arg.get<std::string>().empty()) {
      script_error(source, a.where, "expected a button label, e.g. \"Optimise\"");
    }
    a.name = arg.get<std::string>();
  } else if (verb == "drag_knot") {
    a.kind = ActionKind::kDragKnot;
    if (!arg.is_object()) {
      script_error(source, a.where, "expected {\"input\": 1..3, \"knot\": k, \"value\": v}");
    }
    for (const auto& [key, value] : arg.items()) {
      if (key != "input" && key != "knot" && key != "value") {
        script_error(source, a.where + "/" + json_pointer_token(key),
                     "unexpected field (input, knot, value)");
      }
    }
    if (!arg.contains("input") || !arg["input"].is_number_integer() || arg["input"] < 1 ||
        arg["input"] > 3) {
      script_error(source, a.where + "/input", "expected the input 1, 2 or 3 (u1, u2, u3)");
    }
    // No spline has more than kMaxSplineIntervals + 1 knots; a larger index must not wrap
    // around in the int below (99999999999 read as 1215752191).
    if (!arg.contains("knot") || !arg["knot"].is_number_integer() || arg["knot"] < 0 ||
        arg["knot"] > kMaxSplineIntervals) {
      script_error(source, a.where + "/knot",
                   "expected a knot index in [0, " + std::to_string(kMaxSplineIntervals) +
                       "], got " +
                       shortened(arg.contains("knot") ? arg["knot"].dump() : "nothing"));
    }
    if (!arg.contains("value") || !arg["value"].is_number() ||
        !std::isfinite(arg["value"].get<double>())) {
      script_error(source, a.where + "/value", "expected a finite number [N·m]");
    }
    a.input = arg["input"].get<int>();
    a.knot = arg["knot"].get<int>();
    a.number = arg["value"].get<double>();
  } else if (verb == "wait") {
    a.kind = ActionKind::kWaitIdle;
    if (arg != "idle") script_error(source, a.where, "expected \"idle\"");
  } else if (verb == "wait_iterations" || verb == "frames") {
    a.kind = verb == "frames" ? ActionKind::kFrames : ActionKind::kWaitIterations;
    const int most = verb == "frames" ? kMaxScriptFrames : kMaxScriptIterations;
    if (!arg.is_number_integer() || arg < 1 || arg > most) {
      script_error(source, a.where, "expected an integer in [1, " + std::to_string(most) + "]");
    }
    a.count = arg.get<int>();
  } else if (verb == "snapshot") {
    a.kind = ActionKind::kSnapshot;
    a.name = output_name(arg, ".png", source, a.where);
  } else if (verb == "save") {
    a.kind = ActionKind::kSave;
    a.name = output_name(arg, ".json", source, a.where);
  } else if (verb == "key") {
    a.kind = ActionKind::kKey;
    if (!arg.is_string()) script_error(source, a.where, "expected a key such as \"ctrl+z\"");
    std::string chord = arg.get<std::string>();
    std::transform(chord.begin(), chord.end(), chord.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    a.name = chord;
    std::stringstream parts(chord);
    std::string part;
    std::vector<std::string> tokens;
    while (std::getline(parts, part, '+')) tokens.push_back(part);
    if (tokens.empty()) script_error(source, a.where, "expected a key such as \"ctrl+z\"");
    for (std::size_t i = 0; i + 1 < tokens.size(); ++i) {
      if (tokens[i] == "ctrl") {
        a.ctrl = true;
      } else if (tokens[i] == "shift") {
        a.shift = true;
      } else if (tokens[i] == "alt") {
        a.alt = true;
      } else {
        script_error(source, a.where,
                     "unknown modifier \"" + shortened(tokens[i]) + "\" (ctrl, shift, alt)");
      }
    }
    a.key = key_index(tokens.back());
    if (a.key < 0) {
      script_error(source, a.where,
                   "unknown key \"" + shortened(tokens.back()) +
                       "\" (a letter, a digit, space, enter, escape, tab, backspace, delete, "
                       "arrows, home, end, f1, f5, =, -)");
    }
  }
  return a;
}

}  // namespace

std::vector<ScriptAction> parse_script(std::string_view text, const std::string& source) {
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    script_error(source, "",
                 "empty: a script is a JSON list of actions, e.g. [{\"click\": \"Optimise\"}]");
  }
  const Json doc = parse_json(text, source);
  if (!doc.is_array()) {
    script_error(source, "", "expected a JSON list of actions, e.g. [{\"click\": \"Optimise\"}]");
  }
  std::vector<ScriptAction> actions;
  for (std::size_t i = 0; i < doc.size(); ++i) actions.push_back(parse_action(doc[i], i, source));
  return actions;
}

std::vector<ScriptAction> load_script(const std::filesystem::path& path) {
  return parse_script(io::read_file(path, io::kMaxSmallFileBytes, "a script").text, path.string());
}

}  // namespace felis::workbench
