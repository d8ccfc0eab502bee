// libFuzzer target: felis::workbench::parse_script on arbitrary bytes (script_input_check.hpp says
// what must hold). A violated property aborts, so libFuzzer stores the input as a crasher.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "script_input_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto defect = felis::fuzz::script_input_defect({reinterpret_cast<const char*>(data), size});
  if (defect) {
    std::fprintf(stderr, "script_fuzzer: %s\n", defect->c_str());
    std::abort();
  }
  return 0;
}
