// libFuzzer target: felis::parse_session on arbitrary bytes (session_input_check.hpp says what
// must hold). A violated property aborts, so libFuzzer stores the input as a crasher.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "felis/session/format.hpp"
#include "session_input_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto defect =
      felis::fuzz::session_input_defect({reinterpret_cast<const char*>(data), size});
  if (defect) {
    std::fprintf(stderr, "session_fuzzer: %s\n", defect->c_str());
    std::abort();
  }
  return 0;
}
