# felis_session: the JSON session format, the parameter table and atomic saving. Links the engine
# and nlohmann_json (and, privately, felis_png_text: a session read from a PNG); no UI.
add_library(felis_session
  src/session.cpp
  src/parameters.cpp
  src/polish_session.cpp
)
target_include_directories(felis_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(felis_session PUBLIC felis_engine felis_polish felis_io
                      nlohmann_json::nlohmann_json PRIVATE felis_png_text)
target_compile_options(felis_session PRIVATE ${FELIS_WARNINGS})
