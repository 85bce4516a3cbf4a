# The hwm executable: command line, --batch runner and viewer.
add_library(hwm_cli STATIC
  cli/args.cpp
  cli/command_context.cpp
  cli/command_table.cpp
  cli/info.cpp
  cli/params.cpp
  cli/watermark_commands.cpp
  cli/embed_command.cpp
  cli/attack_params.cpp
  cli/attack_command.cpp
  cli/metrics_command.cpp
  cli/remesh_command.cpp
  cli/fp_trial_command.cpp
  cli/params_command.cpp
  report/watermark_reports.cpp
  report/remesh_report.cpp
  session/session.cpp
)
target_include_directories(hwm_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The authentication map's class values only (engine/colormap.h is header-only here; hwm_cli stays GL-free).
target_include_directories(hwm_cli PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(hwm_cli PUBLIC hwm_watermark nlohmann_json::nlohmann_json)

# The GL side of the app: batch renders and the viewer (engine + ImGui).
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
add_library(hwm_gui STATIC
  render/scene.cpp
  batch/batch.cpp
  batch/eval_report.cpp
  # `hwm eval`: a command like the others, built here because its ROC plot is drawn through engine/.
  cli/eval_command.cpp
  viewer/job_runner.cpp
  viewer/viewer.cpp
  viewer/viewer_jobs.cpp
  viewer/viewer_scene.cpp
  viewer/viewer_keys.cpp
  viewer/viewer_history.cpp
  viewer/viewer_script.cpp
  viewer/panel_info.cpp
  viewer/panel_watermark.cpp
  viewer/panel_attack.cpp
  viewer/panel_view.cpp
  viewer/panel_results.cpp
  viewer/widgets.cpp
  viewer/synthetic_input.cpp
  viewer/text_wrap.cpp
  viewer/prefs.cpp
  viewer/param_fields.cpp
  viewer/script.cpp
  viewer/file_browser.cpp
)
target_include_directories(hwm_gui PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hwm_gui PUBLIC hwm_cli hwm_engine PRIVATE PkgConfig::IMGUI)

add_executable(hwm main.cpp)
target_compile_definitions(hwm PRIVATE HWM_VERSION="${PROJECT_VERSION}")
target_link_libraries(hwm PRIVATE hwm_gui)

# `cmake --install build` (or `make install` in build/): hwm on PATH (CMAKE_INSTALL_PREFIX/bin, /usr/local/bin by
# default) and the bundled meshes in share/hwm/assets, where the viewer looks for its default mesh.
include(GNUInstallDirs)
install(TARGETS hwm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${CMAKE_SOURCE_DIR}/assets/bunny_semiregular.off ${CMAKE_SOURCE_DIR}/assets/bunny_irregular.obj
              ${CMAKE_SOURCE_DIR}/assets/README.md
        DESTINATION ${CMAKE_INSTALL_DATADIR}/hwm/assets)

# The Python module `hwm` (docs/python.md).
option(HWM_BUILD_PYTHON "Build the Python module hwm (pybind11-dev, python3-dev, python3-numpy)" ON)
if(HWM_BUILD_PYTHON)
  add_subdirectory(python)
endif()
