# felis_session: the session as a value (session.cpp), the parameter table above it
# (parameters.cpp, parameter_text.cpp, validate.cpp), the JSON format on top (parse_json.cpp,
# format_*.cpp) and file I/O (files.cpp). Links the engine, the polish's method driver and
# nlohmann_json (and, privately, felis_png_text: a session read from a PNG); no UI.
add_library(felis_session
  src/session.cpp
  src/parameters.cpp
  src/parameter_rows.cpp
  src/parameter_rows_mlsl.cpp
  src/parameter_text.cpp
  src/validate.cpp
  src/parse_json.cpp
  src/format_read.cpp
  src/format_method.cpp
  src/format_mlsl.cpp
  src/format_write.cpp
  src/files.cpp
)
target_include_directories(felis_session PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(felis_session PUBLIC felis_engine felis_polish felis_io
                      nlohmann_json::nlohmann_json PRIVATE felis_png_text)
target_compile_options(felis_session PRIVATE ${FELIS_WARNINGS})
