# Unit tests per module (tests/<area>/), golden script tests, benchmarks, fuzz harness.
include(GoogleTest)
foreach(area base cli interpreter runtime sim planner policy experiments cluster golden bench fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

if(TARGET tessera)
  add_test(NAME docs/language_reference_up_to_date
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs_up_to_date.sh $<TARGET_FILE:tessera>
                   ${PROJECT_SOURCE_DIR})
endif()

# Every experiment script parses and names only what exists (the heavy ones are not run here).
if(TARGET tessera)
  file(GLOB experiment_scripts CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scripts/*.tess)
  add_test(NAME scripts/check COMMAND tessera check ${experiment_scripts})
endif()

# The README's main job at toy scale (a few demos, steps and trials): the whole script runs.
if(TARGET tessera)
  add_test(NAME scripts/quickstart_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_CURRENT_BINARY_DIR}/quickstart_smoke)
  set_tests_properties(scripts/quickstart_clean PROPERTIES FIXTURES_SETUP quickstart_out)
  add_test(NAME scripts/quickstart_smoke
           COMMAND tessera run ${PROJECT_SOURCE_DIR}/scripts/quickstart.tess --out ${CMAKE_CURRENT_BINARY_DIR}/quickstart_smoke
                   --set steps=10 --set trials=1 --set demos=4)
  set_tests_properties(scripts/quickstart_smoke PROPERTIES PASS_REGULAR_EXPRESSION "report: .*index.html"
                                                     FIXTURES_REQUIRED quickstart_out)
endif()

# The tree is formatted (.clang-format); clang-format comes from .ci/packages/format.txt.
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  add_test(NAME format/clang_format
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh ${PROJECT_SOURCE_DIR})
endif()
