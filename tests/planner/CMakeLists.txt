# planner_tests: derivatives, solves, the success sweep, determinism and replay (label planner).
if(TARGET tess_planner)
  file(GLOB sources CONFIGURE_DEPENDS *.cpp)
  add_executable(planner_tests ${sources})
  target_link_libraries(planner_tests PRIVATE tess_planner GTest::gtest GTest::gtest_main)
  set_property(DIRECTORY PROPERTY LABELS planner)
  # One BLAS thread: MUMPS's tiny dense blocks only lose from OpenBLAS's threads.
  gtest_discover_tests(planner_tests PROPERTIES LABELS planner ENVIRONMENT OPENBLAS_NUM_THREADS=1
                       DISCOVERY_TIMEOUT 60)
endif()
