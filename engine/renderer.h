// Mesh rendering on OpenGL 3.3 core: smooth or flat shading, wireframe overlay, per-vertex scalars
// through a colormap texture, screen-space overlays (colour bar), offscreen renders of any size into
// a framebuffer object, read back as an Image (optionally with a transparent background), and a cached
// draw for the viewer that shows the last picture again while nothing it depends on changed, or draws a
// coarse proxy triangle list while the camera moves. Needs a
// current context (Window or OsmesaContext) whose GL functions were loaded with load_gl().
#pragma once

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/camera.h"
#include "engine/colormap.h"
#include "engine/image.h"

namespace hwm::engine {

struct OffscreenTarget;

// Loads the GL 3.3 core functions through `get_proc` (glfwGetProcAddress or OSMesaGetProcAddress).
// Throws std::runtime_error when the context lacks OpenGL 3.3.
void load_gl(void* (*get_proc)(const char*));
std::string gl_description();  // "OpenGL 4.5 (Core Profile) Mesa ..., llvmpipe ..."

struct RenderStyle {
  bool flat = false;
  bool wireframe = false;
  bool scalars = false;  // colour by the scalar buffer
  bool colors = false;   // colour by the per-vertex RGB buffer (set_colors: a texture sampled at the vertices)
  Colormap colormap = Colormap::kViridis;
  std::array<float, 2> range{0, 1};
  std::array<float, 3> base_color{0.80f, 0.80f, 0.82f};
  std::array<float, 3> line_color{0.12f, 0.12f, 0.14f};
  float line_weight = 0.55f;  // wireframe: how far from the surface's colour towards line_color (1: pure)
  std::array<float, 4> background{1, 1, 1, 1};
  // A headlight (from the eye: every visible face lit), or a fixed light from world direction light_dir
  // (towards the light; turning the mesh shows its relief as a lamp on a desk would).
  bool headlight = true;
  std::array<float, 3> light_dir{-0.4f, 0.7f, 0.6f};
  bool colorbar = false;  // draw the colour bar (or the authentication legend) at the right
  std::string colorbar_title;
  std::string colorbar_unit;  // under the title, e.g. "mesh units"
};

class MeshRenderer {
 public:
  MeshRenderer();
  ~MeshRenderer();
  MeshRenderer(const MeshRenderer&) = delete;
  MeshRenderer& operator=(const MeshRenderer&) = delete;

  // Three floats per vertex, three indices per triangle; computes area-weighted vertex normals.
  void set_mesh(const std::vector<float>& positions, const std::vector<unsigned>& indices);
  // One value per vertex; re-uploads only the scalar buffer. Throws std::invalid_argument on a size mismatch.
  void set_scalars(const std::vector<float>& values);
  void clear_scalars();
  // Three floats in [0, 1] per vertex (RGB), shown where RenderStyle::colors is set. Throws
  // std::invalid_argument on a size mismatch.
  void set_colors(const std::vector<float>& rgb);
  void clear_colors();
  bool has_mesh() const { return index_count_ > 0; }
  int mesh_uploads() const { return mesh_uploads_; }
  int scalar_uploads() const { return scalar_uploads_; }
  std::array<float, 3> bbox_min() const { return lo_; }
  std::array<float, 3> bbox_max() const { return hi_; }

  // Draws into the bound framebuffer's viewport (x, y, w, h in pixels, y from the bottom); clears it.
  void draw(const Camera& camera, const RenderStyle& style, int x, int y, int w, int h);
  // As draw() into the bound fb_w x fb_h framebuffer, through an offscreen picture (4x multisampled) that is
  // shown again, without drawing the mesh, while the camera's matrices, the style, the size and the uploaded
  // buffers stay the same (an idle frame of a million-vertex mesh under llvmpipe drew it each
  // time). Returns whether the mesh was drawn. Unlike draw(), it leaves the rest of the framebuffer as it is.
  // With `coarse` (the viewer sets it while the camera moves) the proxy's triangles are drawn, where set.
  bool draw_cached(const Camera& camera, const RenderStyle& style, int x, int y, int w, int h, int fb_w, int fb_h,
                   bool coarse = false);
  int mesh_draws() const { return mesh_draws_; }
  int coarse_draws() const { return coarse_draws_; }
  // A coarser triangle list over the mesh's vertices (a semiregular mesh's coarser level), drawn instead of
  // the mesh by draw_cached(..., coarse), with the mesh's positions, normals and scalars; cleared by
  // set_mesh(). Throws std::invalid_argument on an index beyond the vertices.
  void set_proxy(const std::vector<unsigned>& indices);
  bool has_proxy() const { return proxy_count_ > 0; }
  // Draws `image` with its top-left corner at (x, y) (pixels from the top left of a fb_w x fb_h target).
  void draw_overlay(const Image& image, int x, int y, int fb_w, int fb_h);
  // The colour bar for `style` (cached: rasterised once per set of inputs; the reference stays valid until
  // the next call); `text_scale` 0 picks 2, or 3 from 900 pixels up.
  const Image& colorbar_image(const RenderStyle& style, int height, int text_scale = 0);

  // The strip render_offscreen keeps at the right of a w x h render for the colour bar (0 without one).
  int offscreen_bar_strip(const RenderStyle& style, int w, int h);
  // Renders at w x h into an offscreen framebuffer (4x multisampled) and reads it back.
  Image render_offscreen(const Camera& camera, const RenderStyle& style, int w, int h, bool transparent = false);

 private:
  void upload_colormap(Colormap map);
  void draw_with(const Camera& camera, const RenderStyle& style, int x, int y, int w, int h, bool coarse);
  void draw_texture(unsigned texture, int x, int y, int w, int h, int fb_w, int fb_h, bool bottom_up);
  unsigned program_ = 0, overlay_program_ = 0;
  unsigned vao_ = 0, position_vbo_ = 0, normal_vbo_ = 0, scalar_vbo_ = 0, color_vbo_ = 0, ebo_ = 0, proxy_ebo_ = 0;
  int proxy_count_ = 0, coarse_draws_ = 0;
  unsigned overlay_vao_ = 0, overlay_vbo_ = 0, overlay_texture_ = 0, colormap_texture_ = 0;
  int colormap_loaded_ = -1;
  int vertex_count_ = 0, index_count_ = 0;
  int mesh_uploads_ = 0, scalar_uploads_ = 0, mesh_draws_ = 0;
  long long buffers_generation_ = 0;  // any change of the uploaded buffers
  std::unique_ptr<OffscreenTarget> cache_;
  glm::mat4 cached_view_{0.0f}, cached_projection_{0.0f};
  RenderStyle cached_style_;
  long long cached_generation_ = -1;
  bool cached_coarse_ = false;
  std::array<float, 3> lo_{0, 0, 0}, hi_{1, 1, 1};
  // A few bars by their inputs: a narrow viewer part asks for two text scales every frame (to see which
  // fits), and side-by-side parts for one bar each, without rasterising any of them again.
  std::map<std::string, Image> colorbars_;
};

}  // namespace hwm::engine
