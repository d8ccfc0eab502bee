# Fuzzing: libFuzzer targets (built only with FELIS_FUZZ=ON and clang) and, in every build, a ctest
# test that replays their stored corpus and regression inputs through the same property checks.
#   cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DFELIS_SANITIZE=address \
#         -DFELIS_FUZZ=ON -DFELIS_BUILD_UI=OFF -DFELIS_BUILD_BENCHMARKS=OFF
#   ninja -C build-fuzz session_fuzzer script_fuzzer
#   build-fuzz/tests/fuzz/session_fuzzer -dict=tests/fuzz/session.dict CORPUS_DIR tests/fuzz/corpus/session
#   build-fuzz/tests/fuzz/script_fuzzer -dict=tests/fuzz/script.dict CORPUS_DIR tests/fuzz/corpus/script
option(FELIS_FUZZ "Build the libFuzzer targets (needs clang and FELIS_SANITIZE=address)" OFF)

add_library(felis_fuzz_checks STATIC session_input_check.cpp script_input_check.cpp)
target_include_directories(felis_fuzz_checks PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(felis_fuzz_checks PUBLIC felis_session felis_script)
target_compile_options(felis_fuzz_checks PRIVATE ${FELIS_WARNINGS})

felis_test(fuzz_replay_tests replay_test.cpp)
target_link_libraries(fuzz_replay_tests PRIVATE felis_fuzz_checks)
target_compile_definitions(fuzz_replay_tests
                           PRIVATE FELIS_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                                   FELIS_SESSIONS_DIR="${PROJECT_SOURCE_DIR}/sessions")

if(FELIS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FELIS_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT FELIS_SANITIZE STREQUAL "address")
    message(FATAL_ERROR "FELIS_FUZZ needs -DFELIS_SANITIZE=address, so that a fuzzer finds "
                        "memory errors and undefined behaviour, not only crashes")
  endif()
  # Coverage feedback from the code under test, not only from the fuzz target.
  foreach(target felis_engine felis_polish felis_session felis_script felis_fuzz_checks)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
  foreach(fuzzer session_fuzzer script_fuzzer)
    add_executable(${fuzzer} ${fuzzer}.cpp)
    target_link_libraries(${fuzzer} PRIVATE felis_fuzz_checks)
    target_compile_options(${fuzzer} PRIVATE ${FELIS_WARNINGS} -fsanitize=fuzzer)
    target_link_options(${fuzzer} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
