# Felis: trajectory planning for a falling-cat robot (engine, session I/O, CLI, UI).
cmake_minimum_required(VERSION 3.22)
project(felis VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FELIS_BUILD_TESTS "Build the test suite" ON)
option(FELIS_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(FELIS_BUILD_UI "Build the ImGui renderer and workbench" ON)
option(FELIS_WERROR "Treat warnings as errors" OFF)
set(FELIS_SANITIZE "" CACHE STRING "Build with sanitizers: address (ASan + UBSan) or thread (TSan)")

# Warnings on everywhere; results must not depend on the build machine's instruction set, so no
# -march=native and no floating-point contraction: a session reproduces bit for bit on any x86-64.
set(FELIS_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(FELIS_WERROR)
  list(APPEND FELIS_WARNINGS -Werror)
endif()
add_compile_options(-ffp-contract=off)
# Every library is position-independent: the drawing commands' shared library (app/draw) links the
# same static libraries as the executable. Nothing relies on interposing a symbol, so calls within
# a library stay direct and inlinable, as in position-dependent code.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-fno-semantic-interposition)

if(NOT FELIS_SANITIZE STREQUAL "")
  # After the build type's -O3 on the command line, so it wins: a third of the build time, and
  # reports with lines.
  add_compile_options(-O1 -g)
endif()
if(FELIS_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
elseif(FELIS_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT FELIS_SANITIZE STREQUAL "")
  message(FATAL_ERROR "FELIS_SANITIZE must be empty, address or thread, not '${FELIS_SANITIZE}'")
endif()
if(NOT FELIS_SANITIZE STREQUAL "")
  # The sanitizers' default options and suppressions, linked into every executable (app, tests,
  # benchmarks link_libraries() it).
  add_library(felis_sanitizer_defaults OBJECT tests/sanitizers/defaults.cpp)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

add_subdirectory(engine)
add_subdirectory(ui/keys)  # the UI's key codes, header-only
add_subdirectory(ui/input)  # the one input queue, free of ImGui
add_subdirectory(ui/plot_spec)  # what a plot shows, header-only: the CLI's studies describe plots
add_subdirectory(ui/script)  # the workbench's script format needs no display: built always
if(FELIS_BUILD_UI)
  add_subdirectory(ui)
endif()
add_subdirectory(app)

if(FELIS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FELIS_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
