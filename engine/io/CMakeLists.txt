# felis_io: how Felis touches files — the one safe atomic writer every output goes through, reads
# with a stated cap, and the lock a run holds on its session. Plain C++ and POSIX: no JSON, no
# Eigen, no UI. The session format, the UI and the CLI build on it.
add_library(felis_io
  src/error.cpp
  src/files.cpp
)
target_include_directories(felis_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(felis_io PRIVATE ${FELIS_WARNINGS})
