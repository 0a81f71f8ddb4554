# planner_bench: demos per second with both cameras, Ipopt time per stage kind, episode length.
if(TARGET tess_planner)
  add_executable(planner_bench planner_bench.cpp)
  target_link_libraries(planner_bench PRIVATE tess_planner)
endif()
