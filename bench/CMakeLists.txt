# Google Benchmark programs (speed and memory are measured here, never asserted in tests).
if(TARGET felis_sanitizer_defaults)
  link_libraries(felis_sanitizer_defaults)  # executables of a sanitizer build
endif()
find_package(benchmark REQUIRED)

function(felis_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE benchmark::benchmark)
  target_compile_options(${name} PRIVATE ${FELIS_WARNINGS})
endfunction()

felis_benchmark(engine_bench engine_bench.cpp)
target_link_libraries(engine_bench PRIVATE felis_engine)

if(TARGET felis_ui)
  felis_benchmark(render_bench render_bench.cpp)
  target_link_libraries(render_bench PRIVATE felis_ui)
endif()

felis_benchmark(polish_bench polish_bench.cpp)
target_link_libraries(polish_bench PRIVATE felis_polish)

# pso+polish's stagnation hand-over on the paper preset: CPU time, hand-over iteration, J per seed.
add_executable(handover_bench handover_bench.cpp)
target_link_libraries(handover_bench PRIVATE felis_session)
target_compile_options(handover_bench PRIVATE ${FELIS_WARNINGS})
# NLopt's global algorithms on the paper preset: the measurement behind the mlsl method.
find_package(NLopt 2.7 REQUIRED CONFIG)
add_executable(global_bench global_bench.cpp)
if(TARGET NLopt::nlopt)
  target_link_libraries(global_bench PRIVATE felis_polish NLopt::nlopt)
else()
  target_link_libraries(global_bench PRIVATE felis_polish NLopt::nlopt_cxx)
endif()
target_compile_options(global_bench PRIVATE ${FELIS_WARNINGS})

if(TARGET felis_workbench)
  felis_benchmark(workbench_bench workbench_bench.cpp)
  target_link_libraries(workbench_bench PRIVATE felis_workbench)
  target_compile_definitions(workbench_bench PRIVATE FELIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The optimiser's rate while the workbench shows it (resting loop against a frame every turn).
  add_executable(run_rate_bench run_rate_bench.cpp)
  target_link_libraries(run_rate_bench PRIVATE felis_workbench)
  target_compile_options(run_rate_bench PRIVATE ${FELIS_WARNINGS})
  target_compile_definitions(run_rate_bench PRIVATE FELIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# The scalar pagmo2 PSO process that bench/process_bench.sh times felis against (libpagmo-dev).
find_package(Pagmo CONFIG QUIET)
if(Pagmo_FOUND)
  add_executable(pagmo_baseline pagmo_baseline.cpp)
  target_link_libraries(pagmo_baseline PRIVATE Pagmo::pagmo)
  target_compile_options(pagmo_baseline PRIVATE ${FELIS_WARNINGS})
else()
  message(STATUS "pagmo2 not found: bench/pagmo_baseline is not built (install libpagmo-dev)")
endif()

# The headless-Chromium driver of the browser tests (built with the tests).
if(TARGET felis_browser)
  felis_benchmark(browser_bench browser_bench.cpp)
  target_link_libraries(browser_bench PRIVATE felis_browser)
endif()

# What a served frame costs to encode: JPEG against PNG, a changed rectangle, finding it.
if(TARGET felis_serve)
  felis_benchmark(frames_bench frames_bench.cpp)
  target_link_libraries(frames_bench PRIVATE felis_serve felis_workbench)
  target_compile_definitions(frames_bench PRIVATE FELIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# felis serve in a headless Chromium: frames per second, latency, bytes, idle CPU.
if(TARGET felis_browser AND TARGET felis_serve)
  add_executable(serve_bench serve_bench.cpp)
  target_link_libraries(serve_bench PRIVATE felis_browser felis_workbench)
  target_include_directories(serve_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/serve)
  target_compile_options(serve_bench PRIVATE ${FELIS_WARNINGS})
  target_compile_definitions(serve_bench PRIVATE FELIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                 FELIS_BINARY="$<TARGET_FILE:felis>")
  add_dependencies(serve_bench felis)
endif()
