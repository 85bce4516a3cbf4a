# The libFuzzer targets (docs/reliability.md). Two ways to build them:
# - HWM_FUZZ=ON with clang (./scripts/fuzz): real fuzzers, -fsanitize=fuzzer,address,undefined;
# - the ordinary test build: fuzz_replay_TARGET, each target over its seeds and regression files, one ctest
#   test per target, so that every finding stays fixed.
set(HWM_FUZZ_TARGETS fuzz_read_off fuzz_read_obj fuzz_read_ply fuzz_read_stl fuzz_read_gz fuzz_read_glb fuzz_analysis
                     fuzz_extract fuzz_params)
# The batch job and GUI script checks live in the app's libraries (hwm_gui).
if(TARGET hwm_gui)
  list(APPEND HWM_FUZZ_TARGETS fuzz_batch fuzz_script)
endif()
set(HWM_FUZZ_FIXTURE ${HWM_SHARED_DIR}/meshes/semiregular/fixtures/wtt_ico_12_42_162_642.off)
set(HWM_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})

function(hwm_fuzz_sources target out)
  set(extra "")
  if(target STREQUAL "fuzz_params")
    set(extra ${CMAKE_SOURCE_DIR}/app/cli/params.cpp ${CMAKE_SOURCE_DIR}/app/cli/args.cpp
              ${CMAKE_SOURCE_DIR}/app/report/watermark_reports.cpp)
  endif()
  set(${out} ${HWM_FUZZ_DIR}/${target}.cpp ${extra} PARENT_SCOPE)
endfunction()

function(hwm_fuzz_setup exe)
  target_include_directories(${exe} PRIVATE ${HWM_FUZZ_DIR} ${CMAKE_SOURCE_DIR}/app)
  target_compile_definitions(${exe} PRIVATE HWM_FUZZ_FIXTURE="${HWM_FUZZ_FIXTURE}")
  target_link_libraries(${exe} PRIVATE hwm_watermark nlohmann_json::nlohmann_json)
  if(${exe} MATCHES "fuzz_batch|fuzz_script")
    target_link_libraries(${exe} PRIVATE hwm_gui)
  endif()
endfunction()

foreach(target ${HWM_FUZZ_TARGETS})
  hwm_fuzz_sources(${target} sources)
  if(HWM_FUZZ)
    add_executable(${target} ${sources})
    hwm_fuzz_setup(${target})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_replay_${target} ${sources} ${HWM_FUZZ_DIR}/replay_main.cpp)
    hwm_fuzz_setup(fuzz_replay_${target})
    set(inputs ${HWM_FUZZ_DIR}/seeds/${target} ${HWM_FUZZ_DIR}/regressions/${target})
    add_test(NAME ${target}_regressions COMMAND fuzz_replay_${target} ${inputs})
  endif()
endforeach()
