# GLSL sources embedded into the binary at build time (hwm_shaders), so the product needs no files at run time.
set(HWM_SHADER_FILES
  ${CMAKE_CURRENT_SOURCE_DIR}/mesh.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/mesh.frag
  ${CMAKE_CURRENT_SOURCE_DIR}/overlay.vert
  ${CMAKE_CURRENT_SOURCE_DIR}/overlay.frag)
set(HWM_SHADER_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
string(REPLACE ";" "," HWM_SHADER_LIST "${HWM_SHADER_FILES}")
add_custom_command(
  OUTPUT ${HWM_SHADER_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${HWM_SHADER_CPP} -DSOURCES=${HWM_SHADER_LIST}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${HWM_SHADER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding GLSL shaders" VERBATIM)
add_library(hwm_shaders STATIC ${HWM_SHADER_CPP})
