# data_bench: dataset write / read throughput and compression for gzip levels and chunk sizes.
add_executable(data_bench data_bench.cpp)
target_link_libraries(data_bench PRIVATE tess_data)
target_include_directories(data_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/runtime/data)
