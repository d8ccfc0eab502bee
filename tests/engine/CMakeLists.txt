felis_test(engine_tests
  model_test.cpp
  controls_test.cpp
  integrate_test.cpp
  problem_test.cpp
  pso_test.cpp
  thread_pool_test.cpp
  pi_fraction_test.cpp
)
target_link_libraries(engine_tests PRIVATE felis_engine)
