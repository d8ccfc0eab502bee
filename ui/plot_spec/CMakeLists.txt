# felis_plot_spec: what a plot shows (series, targets, scales), header-only and free of ImGui, so
# that the CLI builds a study's figure without a display library and the draw library draws it.
add_library(felis_plot_spec INTERFACE)
target_include_directories(felis_plot_spec INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
