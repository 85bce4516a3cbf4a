#version 330 core
// Blinn-Phong shading under a headlight (from the eye) or a fixed light (u_light_dir, in view space);
// smooth (interpolated normals) or flat (screen-space derivatives); scalars mapped through a colormap
// texture over [u_range.x, u_range.y], or per-vertex colours (a texture sampled at the vertices); wireframe lines are the surface's colour taken u_line_weight of the
// way to the line colour, so that a dense wireframe over a heatmap stays readable (pure dark lines turned a
// distance map almost black).
in vec3 v_view_position;
in vec3 v_view_normal;
in float v_scalar;
in vec3 v_color;

uniform int u_flat;
uniform int u_use_scalars;
uniform int u_use_colors;
uniform int u_line_pass;
uniform vec2 u_range;
uniform vec3 u_base_color;
uniform vec3 u_line_color;
uniform float u_line_weight;
uniform int u_headlight;
uniform vec3 u_light_dir;  // towards the light, view space (the fixed light)
uniform sampler2D u_colormap;

out vec4 frag_color;

void main() {
  vec3 n = u_flat == 1 ? normalize(cross(dFdx(v_view_position), dFdy(v_view_position))) : normalize(v_view_normal);
  vec3 view_dir = normalize(-v_view_position);
  if (dot(n, view_dir) < 0.0) n = -n;  // two-sided lighting for open meshes
  vec3 albedo = u_base_color;
  if (u_use_scalars == 1) {
    float span = u_range.y - u_range.x;
    float t = span > 0.0 ? clamp((v_scalar - u_range.x) / span, 0.0, 1.0) : 0.5;
    albedo = texture(u_colormap, vec2(t, 0.5)).rgb;
  }
  if (u_use_colors == 1) albedo = v_color;
  vec3 l = u_headlight == 1 ? view_dir : normalize(u_light_dir);
  float diffuse = max(dot(n, l), 0.0);
  vec3 h = u_headlight == 1 ? view_dir : normalize(l + view_dir);  // headlight: the half vector is the view direction
  float specular = pow(max(dot(n, h), 0.0), 48.0) * 0.15;
  vec3 color = albedo * (0.25 + 0.75 * diffuse) + vec3(specular);
  if (u_line_pass == 1) color = mix(color, u_line_color, u_line_weight);
  frag_color = vec4(color, 1.0);
}
