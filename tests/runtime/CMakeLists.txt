# runtime_tests: the design module's GoogleTest executable from every tests/runtime/*_test.cpp;
# the other runtime modules keep their tests in tests/runtime/<module>/.
file(GLOB runtime_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(runtime_tests ${runtime_test_sources})
target_link_libraries(runtime_tests PRIVATE tess_design GTest::gtest GTest::gtest_main)
target_include_directories(runtime_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# Labels through the directory: gtest_discover_tests would split a label list into properties.
set_property(DIRECTORY PROPERTY LABELS runtime design)
gtest_discover_tests(runtime_tests DISCOVERY_TIMEOUT 60)
if(TARGET tessera)
  add_test(NAME runtime/covering_interrupt
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/covering_interrupt_test.sh $<TARGET_FILE:tessera>)
  set_tests_properties(runtime/covering_interrupt PROPERTIES TIMEOUT 180)
endif()

foreach(module data report experiment cache)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
