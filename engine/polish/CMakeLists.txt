# felis_polish: exact gradients of the discretised problem and the gradient-based polish (NLopt),
# beside felis_engine so that the engine itself keeps linking Eigen only.
find_package(NLopt 2.7 REQUIRED CONFIG)
if(TARGET NLopt::nlopt)
  set(FELIS_NLOPT_TARGET NLopt::nlopt)
else()
  set(FELIS_NLOPT_TARGET NLopt::nlopt_cxx)
endif()

add_library(felis_polish
  src/gradient.cpp
  src/polish.cpp
  src/method.cpp
  src/mlsl.cpp
  src/report.cpp
)
target_include_directories(felis_polish PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(felis_polish PUBLIC felis_engine PRIVATE ${FELIS_NLOPT_TARGET})
target_compile_options(felis_polish PRIVATE ${FELIS_WARNINGS})
