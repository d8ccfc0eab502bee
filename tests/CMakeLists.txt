# Tests mirror the source folders; every test binary is registered with ctest.
if(TARGET felis_sanitizer_defaults)
  link_libraries(felis_sanitizer_defaults)  # executables of a sanitizer build
endif()
find_package(GTest REQUIRED)
include(GoogleTest)

function(felis_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${FELIS_WARNINGS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# Chromium for the browser tests (tests/support/browser.hpp; Debian package chromium): without it
# they are not built, and configure says so.
find_program(FELIS_CHROMIUM NAMES chromium chromium-browser google-chrome
             DOC "Chromium for the browser tests (Debian package chromium)")
if(NOT FELIS_CHROMIUM)
  message(STATUS "Chromium not found (install the chromium package): browser_tests and "
                 "serve_browser_tests are skipped")
endif()

file(GLOB FELIS_TEST_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${FELIS_TEST_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
