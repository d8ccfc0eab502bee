// What the session loader owes any input: a SessionError with a path, or a sound session.
#include "session_input_check.hpp"

#include <exception>
#include <typeinfo>

#include "felis/session/format.hpp"
#include "felis/session/parameters.hpp"
#include "felis/session/session.hpp"

namespace felis::fuzz {

namespace {

constexpr const char* kSource = "fuzz.json";

std::optional<std::string> error_defect(const SessionError& e) {
  if (e.source() != kSource) return "the error does not name the source: " + std::string(e.what());
  if (!e.path().empty() && e.path().front() != '/') {
    return "the error path is not a JSON pointer: " + std::string(e.what());
  }
  if (e.message().empty()) return "the error has no message (path " + e.path() + ")";
  if (e.message().find('\n') != std::string::npos) {
    return "the error message spans several lines: " + std::string(e.what());
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> session_input_defect(std::string_view bytes) {
  Session session;
  try {
    session = parse_session(bytes, kSource);
  } catch (const SessionError& e) {
    return error_defect(e);
  } catch (const std::exception& e) {
    return std::string("parse_session threw ") + typeid(e).name() +
           " instead of SessionError: " + e.what();
  } catch (...) {
    return "parse_session threw something that is not a std::exception";
  }

  // A session that loads is one `felis optimize` and `felis simulate` can use, and saving it
  // loses nothing.
  try {
    validate_session(session, kSource);
    make_problem(session);
    make_pso(session);
    decision_vector(session);
    method_settings(session, kSource);
    method_state(session, kSource);
    const std::string text = dump_session(session);
    const Session again = parse_session(text, "round trip");
    if (dump_session(again) != text) return "dump → parse → dump changes the session";
  } catch (const std::exception& e) {
    return std::string("a session that loaded fails afterwards: ") + typeid(e).name() + ": " +
           e.what();
  }
  return std::nullopt;
}

}  // namespace felis::fuzz
