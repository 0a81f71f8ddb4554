# base_tests: one test file per shared primitive (label base).
file(GLOB sources CONFIGURE_DEPENDS *_test.cpp)
add_executable(base_tests ${sources})
target_link_libraries(base_tests PRIVATE tess_base Eigen3::Eigen GTest::gtest GTest::gtest_main)
gtest_discover_tests(base_tests PROPERTIES LABELS base DISCOVERY_TIMEOUT 60)
