find_package(benchmark REQUIRED)
get_filename_component(HWM_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" ABSOLUTE)
# Google Benchmark suites, separate from the tests: `./build/bench/hwm_bench --benchmark_filter=...`.
add_executable(hwm_bench bench_main.cpp bench_wavelet.cpp bench_watermarks.cpp bench_metrics.cpp bench_remesh.cpp bench_informed.cpp bench_io.cpp)
target_include_directories(hwm_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(hwm_bench PRIVATE HWM_SHARED_DIR="${HWM_SHARED_DIR}")
target_link_libraries(hwm_bench PRIVATE hwm_watermark benchmark::benchmark OpenMeshCore)

# CGAL comparison (benchmark-only dependency, libcgal-dev): off by default, it takes minutes to compile.
option(HWM_BENCH_CGAL "Build the CGAL Hausdorff comparison benchmark" OFF)
if(HWM_BENCH_CGAL)
  find_package(CGAL REQUIRED)
  add_executable(hwm_bench_cgal bench_main.cpp bench_cgal.cpp)
  target_include_directories(hwm_bench_cgal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(hwm_bench_cgal PRIVATE HWM_SHARED_DIR="${HWM_SHARED_DIR}")
  target_link_libraries(hwm_bench_cgal PRIVATE hwm_watermark benchmark::benchmark CGAL::CGAL)
endif()

# Rendering benchmark (needs the app's engine bridge), and whole hwm processes.
if(HWM_BUILD_APP)
  target_sources(hwm_bench PRIVATE bench_process.cpp)
  target_compile_definitions(hwm_bench PRIVATE HWM_EXE="$<TARGET_FILE:hwm>")
  add_dependencies(hwm_bench hwm)
  add_executable(hwm_bench_render bench_main.cpp bench_render.cpp)
  target_include_directories(hwm_bench_render PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(hwm_bench_render PRIVATE HWM_SHARED_DIR="${HWM_SHARED_DIR}")
  target_link_libraries(hwm_bench_render PRIVATE hwm_gui benchmark::benchmark)
endif()

# Informed extraction against other tools' attacks (Open3D, CGAL, OpenMesh; docs/informed.md). Not a test:
# it prints the acceptance table. Needs CGAL (minutes to compile), so it follows HWM_BENCH_CGAL.
if(HWM_BENCH_CGAL)
  add_executable(hwm_informed_stress informed_stress.cpp)
  target_link_libraries(hwm_informed_stress PRIVATE hwm_watermark Open3D::Open3D OpenMeshCore OpenMeshTools CGAL::CGAL)
endif()
