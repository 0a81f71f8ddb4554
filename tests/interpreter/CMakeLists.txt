# Unit tests of the lexer, parser and evaluator.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(interpreter_tests ${sources})
target_link_libraries(interpreter_tests PRIVATE tess_interpreter GTest::gtest_main)
target_include_directories(interpreter_tests PRIVATE ${PROJECT_SOURCE_DIR}/interpreter/src)
gtest_discover_tests(interpreter_tests PROPERTIES LABELS interpreter)
if(TARGET tessera)
  add_test(NAME interpreter/repl_interrupt
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repl_interrupt_test.sh $<TARGET_FILE:tessera>)
  set_tests_properties(interpreter/repl_interrupt PROPERTIES LABELS interpreter TIMEOUT 180)
endif()
