# felis_script: the workbench's script format (read and checked), with no display library, so that
# the fuzz target and the tests can use it in any build. The player is in felis_workbench.
add_library(felis_script src/script_format.cpp)
target_include_directories(felis_script PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(felis_script PUBLIC felis_session felis_keys)
target_compile_options(felis_script PRIVATE ${FELIS_WARNINGS})
