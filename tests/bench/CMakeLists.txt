# Benchmark programs, one folder per area; tests/bench/run.sh prints all their figures.
foreach(area interpreter design sim planner policy data report experiment)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
