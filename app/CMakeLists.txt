# The hwm executable: command line, --batch runner and viewer.
add_library(hwm_cli STATIC
  cli/args.cpp
  cli/info.cpp
  cli/params.cpp
  cli/watermark_commands.cpp
  cli/attack_params.cpp
  cli/attack_command.cpp
  cli/metrics_command.cpp
)
target_include_directories(hwm_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hwm_cli PUBLIC hwm_watermark nlohmann_json::nlohmann_json)

add_executable(hwm main.cpp)
target_link_libraries(hwm PRIVATE hwm_cli)
