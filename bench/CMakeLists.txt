find_package(benchmark REQUIRED)
get_filename_component(HWM_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" ABSOLUTE)
# Google Benchmark suites, separate from the tests: `./build/bench/hwm_bench --benchmark_filter=...`.
add_executable(hwm_bench bench_main.cpp bench_wavelet.cpp bench_watermarks.cpp bench_metrics.cpp)
target_include_directories(hwm_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(hwm_bench PRIVATE HWM_SHARED_DIR="${HWM_SHARED_DIR}")
target_link_libraries(hwm_bench PRIVATE hwm_watermark benchmark::benchmark)
