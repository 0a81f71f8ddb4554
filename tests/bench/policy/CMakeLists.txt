# Benchmarks of the policy network (tessera and its PyTorch reference, and the float GEMM);
# run.sh prints the figures.
add_executable(policy_bench policy_bench.cpp)
target_link_libraries(policy_bench PRIVATE tess_policy)
add_executable(policy_gemm_bench gemm_bench.cpp)
target_link_libraries(policy_gemm_bench PRIVATE tess_policy)
