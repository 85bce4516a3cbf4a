#version 330 core
// Mesh pass: positions, smooth normals, one optional scalar and one optional RGB colour per vertex.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in float a_scalar;
layout(location = 3) in vec3 a_color;

uniform mat4 u_view;
uniform mat4 u_projection;

out vec3 v_view_position;
out vec3 v_view_normal;
out float v_scalar;
out vec3 v_color;

void main() {
  vec4 p = u_view * vec4(a_position, 1.0);
  v_view_position = p.xyz;
  v_view_normal = mat3(u_view) * a_normal;
  v_scalar = a_scalar;
  v_color = a_color;
  gl_Position = u_projection * p;
}
