# felis_input: the one input queue every producer feeds (window, serve's pages, scripts, tests) and
# the renderer drains between frames. Free of ImGui and of any display library.
add_library(felis_input STATIC src/input.cpp)
target_include_directories(felis_input PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(felis_input PUBLIC felis_keys)
target_compile_options(felis_input PRIVATE ${FELIS_WARNINGS})
