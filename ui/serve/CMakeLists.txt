# felis_serve: `felis serve`'s server (Boost.Beast: HTTP and WebSocket, header-only, from Debian's
# libboost-dev), the served workbench (input in, JPEG frames out, libjpeg-turbo) and the page,
# embedded at build time from page/.
find_package(Boost 1.74 REQUIRED)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)

set(FELIS_PAGE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/page/index.html
                     ${CMAKE_CURRENT_SOURCE_DIR}/page/app.js
                     ${CMAKE_CURRENT_SOURCE_DIR}/page/style.css)
set(FELIS_PAGE_CPP ${CMAKE_CURRENT_BINARY_DIR}/page_files.cpp)
add_custom_command(
  OUTPUT ${FELIS_PAGE_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${FELIS_PAGE_CPP} "-DINPUTS=${FELIS_PAGE_FILES}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${FELIS_PAGE_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding the page of felis serve"
  VERBATIM)

# What needs neither the network nor the UI: the messages and the frames (unit-tested alone).
add_library(felis_serve_protocol STATIC src/protocol.cpp)
target_include_directories(felis_serve_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(felis_serve_protocol PUBLIC nlohmann_json::nlohmann_json)
target_compile_options(felis_serve_protocol PRIVATE ${FELIS_WARNINGS})

add_library(felis_serve STATIC src/server.cpp src/frames.cpp src/remote.cpp src/page.cpp
                               ${FELIS_PAGE_CPP})
target_include_directories(felis_serve PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(felis_serve PUBLIC felis_serve_protocol felis_workbench Boost::headers
                                  Threads::Threads PRIVATE PkgConfig::TURBOJPEG)
target_compile_options(felis_serve PRIVATE ${FELIS_WARNINGS})
# Asio without its deprecated parts; Beast's own headers are not ours to keep warning-free.
target_compile_definitions(felis_serve PRIVATE BOOST_ASIO_NO_DEPRECATED)
