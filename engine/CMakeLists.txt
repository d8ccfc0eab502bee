# felis_engine: the model, controls, integrators, cost and optimisers. Links Eigen only (no GL,
# ImGui, GLFW or JSON): the UI and the session format build on it, never the other way round.
add_library(felis_engine
  src/model.cpp
  src/controls.cpp
  src/integrate.cpp
  src/problem.cpp
  src/pso.cpp
  src/geometry.cpp
)
target_include_directories(felis_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(felis_engine PUBLIC Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX)
target_compile_options(felis_engine PRIVATE ${FELIS_WARNINGS})

add_subdirectory(session)
add_subdirectory(polish)
