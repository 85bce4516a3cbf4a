# hwm_engine: OpenGL 3.3 core rendering (contexts, shaders, mesh buffers, camera, colormaps, colour bar,
# screenshots). No ImGui and no watermark logic. The GL loader is generated at build time by Debian's
# python3-glad and loads from a GLFW or an OSMesa context alike.
find_program(GLAD_EXECUTABLE glad REQUIRED)
set(HWM_GLAD_DIR ${CMAKE_CURRENT_BINARY_DIR}/glad)
add_custom_command(
  OUTPUT ${HWM_GLAD_DIR}/src/gl.c ${HWM_GLAD_DIR}/include/glad/gl.h
  COMMAND ${GLAD_EXECUTABLE} --api gl:core=3.3 --extensions= --out-path ${HWM_GLAD_DIR} --reproducible --quiet c
  COMMENT "Generating the OpenGL 3.3 core loader with glad")
add_library(hwm_glad STATIC ${HWM_GLAD_DIR}/src/gl.c)
target_include_directories(hwm_glad PUBLIC ${HWM_GLAD_DIR}/include)
set_target_properties(hwm_glad PROPERTIES C_STANDARD 99)
target_compile_options(hwm_glad PRIVATE -w)

pkg_check_modules(GLFW3 REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(glm REQUIRED)

add_library(hwm_engine STATIC
  colormap.cpp
  colorbar.cpp
  image.cpp
  camera.cpp
  renderer.cpp
  osmesa_context.cpp
  window.cpp
)
target_include_directories(hwm_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(hwm_engine
  PUBLIC hwm_glad glm::glm nlohmann_json::nlohmann_json PkgConfig::GLFW3
  PRIVATE hwm_shaders PkgConfig::STB ${CMAKE_DL_LIBS})
# OSMesa is loaded at run time (osmesa_context.cpp): only its header is needed here.
target_include_directories(hwm_engine PRIVATE ${OSMESA_INCLUDE_DIRS})
