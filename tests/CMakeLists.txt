# Unit tests per module (tests/<area>/), golden script tests, benchmarks, fuzz harness.
include(GoogleTest)
foreach(area interpreter runtime sim planner policy golden bench fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

if(TARGET tessera)
  add_test(NAME docs/language_reference_up_to_date
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs_up_to_date.sh $<TARGET_FILE:tessera>
                   ${PROJECT_SOURCE_DIR})
endif()

if(TARGET tessera)
  add_test(NAME scripts/quickstart COMMAND tessera run ${PROJECT_SOURCE_DIR}/scripts/quickstart.tess)
  set_tests_properties(scripts/quickstart PROPERTIES PASS_REGULAR_EXPRESSION "orthogonal   16  0.000     4.500          0 / 0 / 0 / 48")
endif()
