# Tests of the experiment module: workers, progress, observation tokens, policy agent, evaluation.
file(GLOB test_sources CONFIGURE_DEPENDS *_test.cpp)
add_executable(experiment_tests ${test_sources})
target_link_libraries(experiment_tests PRIVATE tess_experiment GTest::gtest GTest::gtest_main)
set_property(DIRECTORY PROPERTY LABELS experiment)
# One thread per test process: ctest -j2 already fills both cores.
gtest_discover_tests(experiment_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT OMP_NUM_THREADS=1 TIMEOUT 120)
