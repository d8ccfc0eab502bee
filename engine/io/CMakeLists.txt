# felis_io: how Felis touches files — the one safe atomic writer every output goes through, reads
# with a stated cap, and the lock a run holds on its session. Plain C++ and POSIX: no JSON, no
# Eigen, no UI. The session format, the UI and the CLI build on it.
add_library(felis_io
  src/error.cpp
  src/files.cpp
)
target_include_directories(felis_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(felis_io PRIVATE ${FELIS_WARNINGS})

# felis_png_text: a text chunk inside a PNG (the session a picture carries). Plain C++ and zlib,
# kept out of felis_io so that reading and writing files needs no compression library.
find_package(ZLIB REQUIRED)
add_library(felis_png_text src/png_text.cpp)
target_include_directories(felis_png_text PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(felis_png_text PUBLIC felis_io PRIVATE ZLIB::ZLIB)
target_compile_options(felis_png_text PRIVATE ${FELIS_WARNINGS})
