# felis_keys: the UI's key codes, header-only, so that the script format (built without a display
# library) and the renderer name the same keys.
add_library(felis_keys INTERFACE)
target_include_directories(felis_keys INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
