felis_test(polish_tests
  gradient_test.cpp
  polish_test.cpp
)
target_link_libraries(polish_tests PRIVATE felis_polish)
