// What the script reader owes any input: a SessionError with a path into the document, or actions
// the player can replay without further checks.
#include "script_input_check.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <exception>
#include <filesystem>
#include <typeinfo>

#include "felis/session/parameters.hpp"
#include "felis/workbench/script_format.hpp"

namespace felis::fuzz {

namespace {

using workbench::ActionKind;
using workbench::ScriptAction;

constexpr const char* kSource = "script.json";

// Where a pointer leads in the document: to a value, to a missing member of an object (a field
// the reader asks for), or nowhere.
bool reaches(const nlohmann::json& doc, const std::string& pointer) {
  if (pointer.empty()) return true;
  try {
    const nlohmann::json::json_pointer p(pointer);
    if (doc.contains(p)) return true;
    const nlohmann::json::json_pointer parent = p.parent_pointer();
    return doc.contains(parent) && doc.at(parent).is_object();
  } catch (const nlohmann::json::exception&) {
    return false;  // not a well-formed pointer (an unescaped '~', say)
  }
}

std::optional<std::string> error_defect(const SessionError& e, std::string_view bytes) {
  if (e.source() != kSource) return "the error does not name the source: " + std::string(e.what());
  if (e.message().empty()) return "the error has no message (path " + e.path() + ")";
  if (e.message().find('\n') != std::string::npos) {
    return "the error message spans several lines: " + std::string(e.what());
  }
  if (!e.path().empty()) {
    const nlohmann::json doc = nlohmann::json::parse(bytes, nullptr, false);
    // nlohmann cannot build a document holding a number beyond a double's range: the reader
    // names where that number is, which only its own marker parse can check.
    if (doc.is_discarded()) {
      if (e.message().rfind("expected a finite number, got ", 0) == 0) return std::nullopt;
      return "an error on bytes that are not JSON names a path: " + std::string(e.what());
    }
    if (!reaches(doc, e.path())) {
      return "the error path does not lead into the script: " + std::string(e.what());
    }
  }
  return std::nullopt;
}

bool inside_out_dir(const std::string& name, const char* extension) {
  const std::filesystem::path path(name);
  if (name.empty() || path.is_absolute() || path.extension() != extension) return false;
  for (const auto& part : path) {
    if (part == "..") return false;
  }
  return true;
}

std::optional<std::string> action_defect(const ScriptAction& a) {
  switch (a.kind) {
    case ActionKind::kSet: {
      const Parameter* p = find_parameter(a.name);
      if (p == nullptr) return "set: unknown parameter '" + a.name + "' accepted";
      if (const auto problem = check_value(*p, a.value)) return "set: " + *problem;
      return std::nullopt;
    }
    case ActionKind::kClick:
      if (a.name.empty()) return std::string("click: empty label accepted");
      return std::nullopt;
    case ActionKind::kDragKnot:
      if (a.input < 1 || a.input > 3) return "drag_knot: input " + std::to_string(a.input);
      if (a.knot < 0) return "drag_knot: knot " + std::to_string(a.knot);
      if (!std::isfinite(a.number)) return std::string("drag_knot: non-finite value");
      return std::nullopt;
    case ActionKind::kWaitIdle:
      return std::nullopt;
    case ActionKind::kWaitIterations:
    case ActionKind::kFrames: {
      const int most = a.kind == ActionKind::kFrames ? workbench::kMaxScriptFrames
                                                     : workbench::kMaxScriptIterations;
      if (a.count < 1 || a.count > most) return "count " + std::to_string(a.count) + " accepted";
      return std::nullopt;
    }
    case ActionKind::kSnapshot:
      if (!inside_out_dir(a.name, ".png")) return "snapshot: \"" + a.name + "\" accepted";
      return std::nullopt;
    case ActionKind::kSave:
      if (!inside_out_dir(a.name, ".json")) return "save: \"" + a.name + "\" accepted";
      return std::nullopt;
    case ActionKind::kKey:
      if (a.key < 0) return "key: \"" + a.name + "\" accepted without a key index";
      return std::nullopt;
  }
  return "an action of unknown kind " + std::to_string(static_cast<int>(a.kind));
}

bool same(const ScriptAction& a, const ScriptAction& b) {
  return a.kind == b.kind && a.where == b.where && a.name == b.name && a.text == b.text &&
         a.value == b.value && a.input == b.input && a.knot == b.knot &&
         (a.number == b.number || (std::isnan(a.number) && std::isnan(b.number))) &&
         a.count == b.count && a.key == b.key && a.ctrl == b.ctrl && a.shift == b.shift &&
         a.alt == b.alt;
}

}  // namespace

std::optional<std::string> script_input_defect(std::string_view bytes) {
  std::vector<ScriptAction> actions;
  try {
    actions = workbench::parse_script(bytes, kSource);
  } catch (const SessionError& e) {
    return error_defect(e, bytes);
  } catch (const std::exception& e) {
    return std::string("parse_script threw ") + typeid(e).name() +
           " instead of SessionError: " + e.what();
  } catch (...) {
    return "parse_script threw something that is not a std::exception";
  }

  const nlohmann::json doc = nlohmann::json::parse(bytes, nullptr, false);
  if (doc.is_discarded() || !doc.is_array()) return "bytes that are not a JSON list were accepted";
  if (doc.size() != actions.size()) {
    return std::to_string(doc.size()) + " elements gave " + std::to_string(actions.size()) +
           " actions";
  }
  for (std::size_t i = 0; i < actions.size(); ++i) {
    const ScriptAction& a = actions[i];
    std::string element = "/";
    element += std::to_string(i);
    if (a.where.rfind(element + "/", 0) != 0 || !reaches(doc, a.where)) {
      return "action " + element + " names \"" + a.where + "\"";
    }
    if (const auto defect = action_defect(a)) return element + ": " + *defect;
  }
  const std::vector<ScriptAction> again = workbench::parse_script(bytes, kSource);
  for (std::size_t i = 0; i < actions.size(); ++i) {
    if (!same(actions[i], again[i])) return "parsing twice gives different actions";
  }
  return std::nullopt;
}

}  // namespace felis::fuzz
