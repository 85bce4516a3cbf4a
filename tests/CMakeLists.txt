find_package(GTest REQUIRED)
include(GoogleTest)

get_filename_component(HWM_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" ABSOLUTE)

add_library(hwm_test_support INTERFACE)
target_include_directories(hwm_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(hwm_test_support INTERFACE
  HWM_SHARED_DIR="${HWM_SHARED_DIR}"
  HWM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  HWM_BINARY_DIR="${CMAKE_BINARY_DIR}")
target_link_libraries(hwm_test_support INTERFACE hwm_watermark GTest::gtest GTest::gtest_main)

# One GoogleTest executable per unit under test.
function(hwm_add_test name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE hwm_test_support)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

hwm_add_test(test_mesh_io)
target_link_libraries(test_mesh_io PRIVATE ZLIB::ZLIB)
hwm_add_test(test_lazy_wavelet)
hwm_add_test(test_watermarks)
hwm_add_test(test_high_capacity)
hwm_add_test(test_fragile)
hwm_add_test(test_attacks)
hwm_add_test(test_metrics)
hwm_add_test(test_evaluation)
hwm_add_test(test_robust_sync)
hwm_add_test(test_remesh)
hwm_add_test(test_informed)
# The fuzz targets' seeds and regression files, replayed without libFuzzer (tests/fuzz, docs/reliability.md).
add_subdirectory(fuzz)

if(HWM_BUILD_APP)
  # One ctest test per script, so that ctest -j spreads them over the cores.
  file(GLOB cli_scripts ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_*.sh)
  foreach(script ${cli_scripts})
    get_filename_component(stem ${script} NAME_WE)
    string(REGEX REPLACE "^cli_" "" part ${stem})
    add_test(NAME cli_${part} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli_tests.sh $<TARGET_FILE:hwm> ${HWM_SHARED_DIR} ${part})
    # COST: a fresh build has no timing data, so the long scripts are started first.
    set_tests_properties(cli_${part} PROPERTIES TIMEOUT 900 COST 200)
  endforeach()
endif()

if(HWM_BUILD_APP)
  # Tests of the app layer (rendering through OSMesa, the job runner, the GUI under Xvfb).
  function(hwm_add_app_test name)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE hwm_test_support hwm_gui)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
  endfunction()
  hwm_add_app_test(test_render)
  hwm_add_app_test(test_job_runner)
  hwm_add_app_test(test_gui)
  add_dependencies(test_gui hwm)
  hwm_add_app_test(test_parameters)
  add_dependencies(test_parameters hwm)
endif()

if(HWM_BUILD_APP AND HWM_BUILD_PYTHON)
  # The Python module and hwm-catalogue (tests/python, pytest from python3-pytest), on the module and the hwm
  # executable of this build.
  set(HWM_PYTHON_TEST_ENV PYTHONPATH=${CMAKE_BINARY_DIR}/python HWM_BIN=$<TARGET_FILE:hwm> HWM_SHARED_DIR=${HWM_SHARED_DIR}
      PYTHONDONTWRITEBYTECODE=1)
  if(HWM_SANITIZE)
    # The module is built with the sanitizers, the interpreter is not: AddressSanitizer's runtime goes first,
    # and libstdc++ with it (else its __cxa_throw interceptor finds no real function and the first C++
    # exception aborts).
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE asan OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so OUTPUT_VARIABLE stdcxx OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND HWM_PYTHON_TEST_ENV "LD_PRELOAD=${asan} ${stdcxx}")
  endif()
  foreach(suite module catalogue)
    add_test(NAME python_${suite}
             COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${suite}.py)
    set_tests_properties(python_${suite} PROPERTIES ENVIRONMENT "${HWM_PYTHON_TEST_ENV}" TIMEOUT 900 COST 150)
  endforeach()
  add_dependencies(_hwm hwm)
endif()
