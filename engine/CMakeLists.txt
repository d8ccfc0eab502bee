# felis_engine: the model, controls, integrators, cost and optimisers. Links Eigen (plus SLEEF's
# deterministic sin/cos, privately, and the C++ threads library) and nothing of the UI: no GL, ImGui, GLFW or JSON.
# The UI and the session format build on it, never the other way round.
add_library(felis_engine
  src/model.cpp
  src/controls.cpp
  src/integrate.cpp
  src/problem.cpp
  src/pso.cpp
  src/geometry.cpp
  src/pi_fraction.cpp
  src/trajectory_csv.cpp
  src/thread_pool.cpp
  src/rk4_lanes_sse2.cpp
  src/rk4_lanes_avx.cpp
)
# The AVX lanes: AVX without FMA, so every lane width gives the same bits (see rk4_lanes.hpp).
set_source_files_properties(src/rk4_lanes_avx.cpp PROPERTIES COMPILE_OPTIONS "-mavx;-mno-fma")
target_include_directories(felis_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# SLEEF supplies sin/cos that give the same bits on every x86-64 and SIMD width.
find_library(SLEEF_LIBRARY sleef REQUIRED)
find_path(SLEEF_INCLUDE_DIR sleef.h REQUIRED)
target_include_directories(felis_engine PRIVATE ${SLEEF_INCLUDE_DIR})
target_link_libraries(felis_engine PUBLIC Eigen3::Eigen PRIVATE ${SLEEF_LIBRARY} Threads::Threads)
target_compile_options(felis_engine PRIVATE ${FELIS_WARNINGS})

add_subdirectory(io)
add_subdirectory(session)
add_subdirectory(polish)
