// The properties the session loader must have on any bytes whatever, shared by the libFuzzer
// target and by the replay test of the stored corpus and regression inputs.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include "felis/session/format.hpp"

namespace felis::fuzz {

// Feeds `bytes` to felis::parse_session and checks what it did: either it throws a SessionError
// that names the source and a JSON pointer (or nothing, for the whole document) with a one-line
// message, or it returns a session that validates, builds its engine objects and survives
// dump → parse → dump unchanged. Returns nullopt when all holds, otherwise what broke.
std::optional<std::string> session_input_defect(std::string_view bytes);

}  // namespace felis::fuzz
