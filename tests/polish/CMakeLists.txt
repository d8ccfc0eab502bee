felis_test(polish_tests
  gradient_test.cpp
  polish_test.cpp
  mlsl_test.cpp
)
target_link_libraries(polish_tests PRIVATE felis_polish)

# The CLI end to end (felis optimize --method …), when the executable is built.
if(TARGET felis)
  add_test(NAME polish_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_polish_test.sh
                                   $<TARGET_FILE:felis> ${PROJECT_SOURCE_DIR}/sessions)
endif()

# felis study --emit-jobs → GNU parallel → felis study collect equals the in-process study.
if(TARGET felis)
  add_test(NAME study_jobs COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/study_jobs_test.sh
                                   $<TARGET_FILE:felis> ${PROJECT_SOURCE_DIR}/sessions)
  set_tests_properties(study_jobs PROPERTIES SKIP_RETURN_CODE 77)
endif()

# The continuation along a study's parameter, end to end (penalty and duration).
if(TARGET felis)
  add_test(NAME study_continuation
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/study_continuation_test.sh $<TARGET_FILE:felis>
                   ${PROJECT_SOURCE_DIR}/sessions ${CMAKE_CURRENT_SOURCE_DIR}/data)
endif()
