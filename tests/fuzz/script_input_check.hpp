// The properties the workbench's script reader must have on any bytes whatever, shared by the
// libFuzzer target and by the replay test of the stored corpus and regression inputs.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace felis::fuzz {

// Feeds `bytes` to felis::workbench::parse_script and checks what it did: either it throws a
// SessionError naming the source, with a one-line message and a JSON pointer that leads into the
// document (or to a missing member of an object in it), or it returns one action per element of
// the list, each naming its element, with every field inside the range the player relies on
// (a known parameter with a checked value, input 1..3, a file name inside --out, a known key...),
// and parsing the same bytes again gives the same actions. Returns nullopt when all holds,
// otherwise what broke.
std::optional<std::string> script_input_defect(std::string_view bytes);

}  // namespace felis::fuzz
