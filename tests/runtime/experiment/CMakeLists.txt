# Tests of the experiment module: workers, progress, observation tokens, policy agent, evaluation,
# stages and their spec files.
file(GLOB test_sources CONFIGURE_DEPENDS *_test.cpp)
if(NOT TARGET tessera)  # stage_test runs `tessera stage SPEC` in a fresh process
  list(REMOVE_ITEM test_sources ${CMAKE_CURRENT_SOURCE_DIR}/stage_test.cpp)
endif()
add_executable(experiment_tests ${test_sources})
target_link_libraries(experiment_tests PRIVATE tess_experiment GTest::gtest GTest::gtest_main)
if(TARGET tessera)
  target_compile_definitions(experiment_tests PRIVATE TESSERA_EXE="$<TARGET_FILE:tessera>")
  add_dependencies(experiment_tests tessera)
endif()
set_property(DIRECTORY PROPERTY LABELS experiment)
# One thread per test process: ctest -j2 already fills both cores.
gtest_discover_tests(experiment_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT OMP_NUM_THREADS=1 TIMEOUT 120)
