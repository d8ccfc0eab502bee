# Helpers shared by tests: a headless Chromium driven over the DevTools protocol (felis_browser),
# for the browser workbench's tests; its own test runs only when Chromium was found here.
add_library(felis_browser STATIC browser.cpp)
target_include_directories(felis_browser PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(felis_browser PUBLIC nlohmann_json::nlohmann_json)
target_compile_options(felis_browser PRIVATE ${FELIS_WARNINGS})

if(NOT FELIS_CHROMIUM)  # tests/CMakeLists.txt looks for it
  return()
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)  # stb_image decodes the screenshots
add_executable(browser_tests browser_test.cpp)
target_link_libraries(browser_tests PRIVATE felis_browser PkgConfig::STB GTest::gtest_main)
target_compile_options(browser_tests PRIVATE ${FELIS_WARNINGS})
# One Chromium at a time: each starts a handful of processes and the machine has two cores.
gtest_discover_tests(browser_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES RESOURCE_LOCK chromium TIMEOUT 120
                                ENVIRONMENT "FELIS_CHROMIUM=${FELIS_CHROMIUM}")
