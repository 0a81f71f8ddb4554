# Tests of the cache-entry lock that concurrent runs share (forked processes as the other runs).
file(GLOB test_sources CONFIGURE_DEPENDS *_test.cpp)
add_executable(cache_tests ${test_sources})
target_link_libraries(cache_tests PRIVATE tess_experiment GTest::gtest GTest::gtest_main)
set_property(DIRECTORY PROPERTY LABELS runtime cache)
gtest_discover_tests(cache_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
