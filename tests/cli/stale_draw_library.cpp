// A draw library of another build, for startup_libraries_test.sh: it exports the entry point with
// the first members of LibraryInfo as every version lays them out (app/draw/draw_api.hpp), but
// another interface and felis version. felis must refuse it before it touches anything else.
#include <cstdint>

namespace {

struct OtherLibraryInfo {
  std::uint32_t interface_version;
  const char* felis_version;
  std::uint64_t layout;
  const void* api;
};

const OtherLibraryInfo kInfo{0, "0.0.0-stale", 0, nullptr};

}  // namespace

extern "C" __attribute__((visibility("default"))) const OtherLibraryInfo* felis_draw_library() {
  return &kInfo;
}
