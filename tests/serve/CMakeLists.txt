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

# The page in a real headless Chromium (the chromium package), one Chromium at a time.
if(NOT FELIS_CHROMIUM)
  return()
endif()
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)  # stb_image reads the screenshots
add_executable(serve_browser_tests browser_test.cpp)
target_link_libraries(serve_browser_tests PRIVATE felis_browser felis_serve felis_workbench
                                                  PkgConfig::STB GTest::gtest_main)
target_compile_options(serve_browser_tests PRIVATE ${FELIS_WARNINGS})
target_include_directories(serve_browser_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(serve_browser_tests PRIVATE
  FELIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FELIS_BINARY="$<TARGET_FILE:felis>"
  FELIS_SHOT_DIR="${CMAKE_CURRENT_BINARY_DIR}")
add_dependencies(serve_browser_tests felis)
gtest_discover_tests(serve_browser_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES RESOURCE_LOCK chromium TIMEOUT 300
                                ENVIRONMENT "FELIS_CHROMIUM=${FELIS_CHROMIUM}")
