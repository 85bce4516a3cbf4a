#include "engine/renderer.h"

#include <glad/gl.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "engine/colorbar.h"

namespace hwm::engine {

const char* shader_source(const char* name);  // embedded by shaders/embed_shaders.cmake

void load_gl(void* (*get_proc)(const char*)) {
  const int version = gladLoadGL(reinterpret_cast<GLADloadfunc>(get_proc));
  if (!version) throw std::runtime_error("cannot load the OpenGL functions");
  if (GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) < 33)
    throw std::runtime_error("OpenGL 3.3 core is required, the context gives " +
                             std::to_string(GLAD_VERSION_MAJOR(version)) + "." + std::to_string(GLAD_VERSION_MINOR(version)));
}

std::string gl_description() {
  const auto s = [](GLenum e) {
    const GLubyte* v = glGetString(e);
    return v ? std::string(reinterpret_cast<const char*>(v)) : std::string("?");
  };
  return "OpenGL " + s(GL_VERSION) + ", " + s(GL_RENDERER);
}

namespace {

// Throws with the info log when shader or program `obj` failed to compile or link (`status`).
template <class GetIv, class GetLog>
void check_status(unsigned obj, GLenum status, GetIv get_iv, GetLog get_log, const std::string& what) {
  int ok = 0;
  get_iv(obj, status, &ok);
  if (ok) return;
  char log[2048];
  get_log(obj, sizeof log, nullptr, log);
  throw std::runtime_error(what + ": " + log);
}

unsigned compile(GLenum type, const char* name) {
  const unsigned sh = glCreateShader(type);
  const char* src = shader_source(name);
  glShaderSource(sh, 1, &src, nullptr);
  glCompileShader(sh);
  check_status(sh, GL_COMPILE_STATUS, glGetShaderiv, glGetShaderInfoLog, std::string("shader ") + name);
  return sh;
}

unsigned link(const char* vs, const char* fs) {
  const unsigned p = glCreateProgram();
  const unsigned v = compile(GL_VERTEX_SHADER, vs), f = compile(GL_FRAGMENT_SHADER, fs);
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  check_status(p, GL_LINK_STATUS, glGetProgramiv, glGetProgramInfoLog, std::string("shader program ") + vs + " + " + fs);
  return p;
}

}  // namespace

// A 4x multisampled colour + depth framebuffer and the single-sample texture it resolves into, w x h.
struct OffscreenTarget {
  unsigned msaa_fb = 0, resolve_fb = 0, color_rb = 0, depth_rb = 0, texture = 0;
  int width = 0, height = 0;
  OffscreenTarget(int w, int h) : width(w), height(h) {
    glGenFramebuffers(1, &msaa_fb);
    glGenFramebuffers(1, &resolve_fb);
    glGenRenderbuffers(1, &color_rb);
    glGenRenderbuffers(1, &depth_rb);
    glGenTextures(1, &texture);
    glBindRenderbuffer(GL_RENDERBUFFER, color_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, 4, GL_RGBA8, w, h);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, 4, GL_DEPTH_COMPONENT24, w, h);
    glBindTexture(GL_TEXTURE_2D, texture);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    GLint prev = 0;
    glGetIntegerv(GL_FRAMEBUFFER_BINDING, &prev);
    glBindFramebuffer(GL_FRAMEBUFFER, resolve_fb);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture, 0);
    bool complete = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    glBindFramebuffer(GL_FRAMEBUFFER, msaa_fb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
    complete = complete && glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(prev));
    if (!complete) {
      release();
      throw std::runtime_error("cannot create a " + std::to_string(w) + " x " + std::to_string(h) + " framebuffer");
    }
  }
  ~OffscreenTarget() { release(); }
  OffscreenTarget(const OffscreenTarget&) = delete;
  OffscreenTarget& operator=(const OffscreenTarget&) = delete;
  // Copies the multisampled picture into the texture (resolve_fb stays bound for reading).
  void resolve() {
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fb);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, msaa_fb);
    glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, resolve_fb);
  }

 private:
  void release() {
    glDeleteFramebuffers(1, &msaa_fb);
    glDeleteFramebuffers(1, &resolve_fb);
    glDeleteRenderbuffers(1, &color_rb);
    glDeleteRenderbuffers(1, &depth_rb);
    glDeleteTextures(1, &texture);
    msaa_fb = resolve_fb = color_rb = depth_rb = texture = 0;
  }
};

MeshRenderer::MeshRenderer() {
  program_ = link("mesh.vert", "mesh.frag");
  overlay_program_ = link("overlay.vert", "overlay.frag");
  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &position_vbo_);
  glGenBuffers(1, &normal_vbo_);
  glGenBuffers(1, &scalar_vbo_);
  glGenBuffers(1, &color_vbo_);
  glGenBuffers(1, &ebo_);
  glGenBuffers(1, &proxy_ebo_);
  glGenVertexArrays(1, &overlay_vao_);
  glGenBuffers(1, &overlay_vbo_);
  glGenTextures(1, &overlay_texture_);
  glGenTextures(1, &colormap_texture_);
}

MeshRenderer::~MeshRenderer() {
  cache_.reset();
  glDeleteProgram(program_);
  glDeleteProgram(overlay_program_);
  const unsigned buffers[] = {position_vbo_, normal_vbo_, scalar_vbo_, color_vbo_, ebo_, proxy_ebo_, overlay_vbo_};
  glDeleteBuffers(7, buffers);
  glDeleteVertexArrays(1, &vao_);
  glDeleteVertexArrays(1, &overlay_vao_);
  glDeleteTextures(1, &overlay_texture_);
  glDeleteTextures(1, &colormap_texture_);
}

void MeshRenderer::set_mesh(const std::vector<float>& pos, const std::vector<unsigned>& idx) {
  vertex_count_ = static_cast<int>(pos.size() / 3);
  index_count_ = static_cast<int>(idx.size());
  std::vector<float> normals(pos.size(), 0.0f);
  for (size_t t = 0; t + 2 < idx.size(); t += 3) {
    const float* a = &pos[3 * idx[t]];
    const float* b = &pos[3 * idx[t + 1]];
    const float* c = &pos[3 * idx[t + 2]];
    const float u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const float n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) normals[3 * idx[t + k] + d] += n[d];
  }
  for (size_t i = 0; i + 2 < normals.size(); i += 3) {
    const float l = std::sqrt(normals[i] * normals[i] + normals[i + 1] * normals[i + 1] + normals[i + 2] * normals[i + 2]);
    if (l > 0) normals[i] /= l, normals[i + 1] /= l, normals[i + 2] /= l;
  }
  lo_ = {INFINITY, INFINITY, INFINITY};
  hi_ = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i + 2 < pos.size(); i += 3)
    for (int k = 0; k < 3; ++k) lo_[k] = std::min(lo_[k], pos[i + k]), hi_[k] = std::max(hi_[k], pos[i + k]);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, position_vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(pos.size() * sizeof(float)), pos.data(), GL_STATIC_DRAW);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(0);
  glBindBuffer(GL_ARRAY_BUFFER, normal_vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(normals.size() * sizeof(float)), normals.data(), GL_STATIC_DRAW);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(1);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * sizeof(unsigned)), idx.data(), GL_STATIC_DRAW);
  glBindVertexArray(0);
  proxy_count_ = 0;
  clear_scalars();
  clear_colors();
  ++mesh_uploads_;
  ++buffers_generation_;
}

void MeshRenderer::set_proxy(const std::vector<unsigned>& indices) {
  for (unsigned i : indices)
    if (i >= static_cast<unsigned>(vertex_count_))
      throw std::invalid_argument("proxy index " + std::to_string(i) + " is beyond the " + std::to_string(vertex_count_) +
                                  " vertices");
  // Uploaded through a binding point the vertex array does not keep, so the mesh's index buffer stays its own.
  glBindBuffer(GL_COPY_WRITE_BUFFER, proxy_ebo_);
  glBufferData(GL_COPY_WRITE_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(unsigned)), indices.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_COPY_WRITE_BUFFER, 0);
  proxy_count_ = static_cast<int>(indices.size());
  ++buffers_generation_;
}

void MeshRenderer::set_scalars(const std::vector<float>& values) {
  if (static_cast<int>(values.size()) != vertex_count_)
    throw std::invalid_argument("scalar field has " + std::to_string(values.size()) + " values for " +
                                std::to_string(vertex_count_) + " vertices");
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, scalar_vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(values.size() * sizeof(float)), values.data(), GL_DYNAMIC_DRAW);
  glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(2);
  glBindVertexArray(0);
  ++scalar_uploads_;
  ++buffers_generation_;
}

void MeshRenderer::clear_scalars() {
  glBindVertexArray(vao_);
  glDisableVertexAttribArray(2);
  glVertexAttrib1f(2, 0.0f);
  glBindVertexArray(0);
  ++buffers_generation_;
}

void MeshRenderer::set_colors(const std::vector<float>& rgb) {
  if (static_cast<int>(rgb.size()) != 3 * vertex_count_)
    throw std::invalid_argument("colour buffer has " + std::to_string(rgb.size()) + " values for " +
                                std::to_string(vertex_count_) + " vertices (3 each)");
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, color_vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(rgb.size() * sizeof(float)), rgb.data(), GL_DYNAMIC_DRAW);
  glVertexAttribPointer(3, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glEnableVertexAttribArray(3);
  glBindVertexArray(0);
  ++scalar_uploads_;
  ++buffers_generation_;
}

void MeshRenderer::clear_colors() {
  glBindVertexArray(vao_);
  glDisableVertexAttribArray(3);
  glVertexAttrib3f(3, 0.8f, 0.8f, 0.82f);
  glBindVertexArray(0);
  ++buffers_generation_;
}

void MeshRenderer::upload_colormap(Colormap map) {
  if (colormap_loaded_ == static_cast<int>(map)) return;
  const std::vector<std::uint8_t> texels = colormap_texels(map);
  glBindTexture(GL_TEXTURE_2D, colormap_texture_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 256, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, texels.data());
  const GLint filter = is_categorical(map) ? GL_NEAREST : GL_LINEAR;
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  colormap_loaded_ = static_cast<int>(map);
}

const Image& MeshRenderer::colorbar_image(const RenderStyle& s, int height, int text_scale) {
  char key[256];
  std::snprintf(key, sizeof key, "%d|%g|%g|%d|%d|", static_cast<int>(s.colormap), s.range[0], s.range[1], height, text_scale);
  const std::string k = key + s.colorbar_title + "|" + s.colorbar_unit;
  auto it = colorbars_.find(k);
  if (it == colorbars_.end()) {
    if (colorbars_.size() >= 8) colorbars_.clear();  // a new range or map: the old bars are not drawn again
    const int scale = text_scale > 0 ? text_scale : height >= 900 ? 3 : 2;
    it = colorbars_.emplace(k, make_colorbar(s.colormap, s.range[0], s.range[1], s.colorbar_title,
                                             std::max(height * 2 / 3, 120), scale, s.colorbar_unit)).first;
  }
  return it->second;
}

void MeshRenderer::draw(const Camera& camera, const RenderStyle& s, int x, int y, int w, int h) {
  draw_with(camera, s, x, y, w, h, false);
}

void MeshRenderer::draw_with(const Camera& camera, const RenderStyle& s, int x, int y, int w, int h, bool coarse) {
  glViewport(x, y, w, h);
  glEnable(GL_SCISSOR_TEST);
  glScissor(x, y, w, h);
  glClearColor(s.background[0], s.background[1], s.background[2], s.background[3]);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_SCISSOR_TEST);
  if (!has_mesh() || w <= 0 || h <= 0) return;
  ++mesh_draws_;
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);
  glUseProgram(program_);
  const glm::mat4 view = camera.view(), proj = camera.projection(static_cast<float>(w) / h);
  glUniformMatrix4fv(glGetUniformLocation(program_, "u_view"), 1, GL_FALSE, &view[0][0]);
  glUniformMatrix4fv(glGetUniformLocation(program_, "u_projection"), 1, GL_FALSE, &proj[0][0]);
  glUniform1i(glGetUniformLocation(program_, "u_flat"), s.flat ? 1 : 0);
  glUniform1i(glGetUniformLocation(program_, "u_use_scalars"), s.scalars ? 1 : 0);
  glUniform1i(glGetUniformLocation(program_, "u_use_colors"), s.colors ? 1 : 0);
  glUniform2f(glGetUniformLocation(program_, "u_range"), s.range[0], s.range[1]);
  glUniform3f(glGetUniformLocation(program_, "u_base_color"), s.base_color[0], s.base_color[1], s.base_color[2]);
  glUniform3f(glGetUniformLocation(program_, "u_line_color"), s.line_color[0], s.line_color[1], s.line_color[2]);
  glUniform1f(glGetUniformLocation(program_, "u_line_weight"), s.line_weight);
  glUniform1i(glGetUniformLocation(program_, "u_line_pass"), 0);
  glUniform1i(glGetUniformLocation(program_, "u_headlight"), s.headlight ? 1 : 0);
  const glm::vec3 light = glm::mat3(view) * glm::vec3(s.light_dir[0], s.light_dir[1], s.light_dir[2]);
  glUniform3f(glGetUniformLocation(program_, "u_light_dir"), light.x, light.y, light.z);
  upload_colormap(s.colormap);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, colormap_texture_);
  glUniform1i(glGetUniformLocation(program_, "u_colormap"), 0);
  const bool proxy = coarse && proxy_count_ > 0;
  const int count = proxy ? proxy_count_ : index_count_;
  glBindVertexArray(vao_);
  if (proxy) glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, proxy_ebo_);  // the vertex array's index buffer, for this draw
  if (s.wireframe) {
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.0f, 1.0f);
  }
  glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
  if (s.wireframe) {
    glDisable(GL_POLYGON_OFFSET_FILL);
    glUniform1i(glGetUniformLocation(program_, "u_line_pass"), 1);
    glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
    glDrawElements(GL_TRIANGLES, count, GL_UNSIGNED_INT, nullptr);
    glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
  }
  if (proxy) glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
  glBindVertexArray(0);
  if (proxy) ++coarse_draws_;
  glDisable(GL_DEPTH_TEST);
}

void MeshRenderer::draw_overlay(const Image& img, int x, int y, int fb_w, int fb_h) {
  if (img.width <= 0 || img.height <= 0) return;
  glBindTexture(GL_TEXTURE_2D, overlay_texture_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, img.width, img.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  draw_texture(overlay_texture_, x, y, img.width, img.height, fb_w, fb_h, false);
}

// The texture's w x h pixels with their top-left corner at (x, y) of a fb_w x fb_h target; `bottom_up` for
// a texture whose first row is the bottom one (a framebuffer's).
void MeshRenderer::draw_texture(unsigned texture, int x, int y, int w, int h, int fb_w, int fb_h, bool bottom_up) {
  glViewport(0, 0, fb_w, fb_h);
  glBindTexture(GL_TEXTURE_2D, texture);
  const float x0 = static_cast<float>(x), y0 = static_cast<float>(y);
  const float x1 = x0 + w, y1 = y0 + h;
  const float t0 = bottom_up ? 1.0f : 0.0f, t1 = 1.0f - t0;
  const float quad[] = {x0, y0, 0, t0, x1, y0, 1, t0, x1, y1, 1, t1, x0, y0, 0, t0, x1, y1, 1, t1, x0, y1, 0, t1};
  glBindVertexArray(overlay_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, overlay_vbo_);
  glBufferData(GL_ARRAY_BUFFER, sizeof quad, quad, GL_STREAM_DRAW);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, 4 * sizeof(float), reinterpret_cast<void*>(2 * sizeof(float)));
  glEnableVertexAttribArray(1);
  glUseProgram(overlay_program_);
  glUniform2f(glGetUniformLocation(overlay_program_, "u_viewport"), static_cast<float>(fb_w), static_cast<float>(fb_h));
  glActiveTexture(GL_TEXTURE0);
  glUniform1i(glGetUniformLocation(overlay_program_, "u_image"), 0);
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  glDrawArrays(GL_TRIANGLES, 0, 6);
  glDisable(GL_BLEND);
  glBindVertexArray(0);
}

int MeshRenderer::offscreen_bar_strip(const RenderStyle& style, int w, int h) {
  if (!style.colorbar || !style.scalars) return 0;
  const int strip = colorbar_image(style, h).width + 16;
  return strip < w / 2 ? strip : 0;
}

Image MeshRenderer::render_offscreen(const Camera& camera, const RenderStyle& style, int w, int h, bool transparent) {
  if (w <= 0 || h <= 0 || w > 16384 || h > 16384)
    throw std::invalid_argument("render size " + std::to_string(w) + " x " + std::to_string(h) + " is out of range");
  GLint prev_fb = 0;
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &prev_fb);
  OffscreenTarget target(w, h);
  Image img(w, h);
  RenderStyle s = style;
  if (transparent) s.background[3] = 0;
  // The colour bar gets its own strip at the right, so it never hides the mesh.
  const int strip = offscreen_bar_strip(style, w, h);
  glBindFramebuffer(GL_FRAMEBUFFER, target.msaa_fb);
  glViewport(0, 0, w, h);
  glClearColor(s.background[0], s.background[1], s.background[2], s.background[3]);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  draw(camera, s, 0, 0, w - strip, h);
  target.resolve();
  if (style.colorbar && style.scalars) {
    const Image& bar = colorbar_image(style, h);
    draw_overlay(bar, w - bar.width - 8, (h - bar.height) / 2, w, h);
  }
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  std::vector<std::uint8_t> rows(img.rgba.size());
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
  for (int y = 0; y < h; ++y)  // GL rows start at the bottom
    std::copy_n(&rows[4 * static_cast<size_t>(h - 1 - y) * w], 4 * static_cast<size_t>(w), img.at(0, y));
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(prev_fb));
  return img;
}

namespace {
bool same_style(const RenderStyle& a, const RenderStyle& b) {
  return a.flat == b.flat && a.wireframe == b.wireframe && a.scalars == b.scalars && a.colors == b.colors && a.colormap == b.colormap &&
         a.range == b.range && a.base_color == b.base_color && a.line_color == b.line_color &&
         a.line_weight == b.line_weight && a.background == b.background && a.headlight == b.headlight &&
         a.light_dir == b.light_dir;
}
}  // namespace

bool MeshRenderer::draw_cached(const Camera& camera, const RenderStyle& style, int x, int y, int w, int h, int fb_w,
                               int fb_h, bool coarse) {
  if (w <= 0 || h <= 0) return false;
  coarse = coarse && proxy_count_ > 0;
  const glm::mat4 view = camera.view(), proj = camera.projection(static_cast<float>(w) / h);
  const bool fresh = cache_ && cache_->width == w && cache_->height == h && cached_generation_ == buffers_generation_ &&
                     cached_coarse_ == coarse && cached_view_ == view && cached_projection_ == proj &&
                     same_style(cached_style_, style);
  GLint prev_fb = 0;
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &prev_fb);
  if (!fresh) {
    if (!cache_ || cache_->width != w || cache_->height != h) {
      cache_.reset();
      cache_ = std::make_unique<OffscreenTarget>(w, h);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, cache_->msaa_fb);
    draw_with(camera, style, 0, 0, w, h, coarse);
    cache_->resolve();
    cached_coarse_ = coarse;
    cached_view_ = view;
    cached_projection_ = proj;
    cached_style_ = style;
    cached_generation_ = buffers_generation_;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(prev_fb));
  draw_texture(cache_->texture, x, fb_h - y - h, w, h, fb_w, fb_h, true);
  return !fresh;
}

}  // namespace hwm::engine
