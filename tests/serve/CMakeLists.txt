# felis serve: its messages and frames (no network), the server against a raw client, and the
# page in a real headless Chromium (browser_test.cpp, when chromium is installed).
if(NOT TARGET felis_serve)
  return()
endif()
felis_test(serve_tests protocol_test.cpp frames_test.cpp server_test.cpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
target_link_libraries(serve_tests PRIVATE felis_serve PkgConfig::TURBOJPEG)
target_compile_definitions(serve_tests PRIVATE
  FELIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FELIS_BINARY="$<TARGET_FILE:felis>")
add_dependencies(serve_tests felis)
