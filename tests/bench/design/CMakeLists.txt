# Benchmarks of the design library: covering-array sizes against the best known, and times.
add_executable(design_bench covering_bench.cpp)
target_link_libraries(design_bench PRIVATE tess_design)
