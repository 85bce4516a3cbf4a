// The 3D view: what each viewport shows, the colour bar, screenshots, the mouse (camera and picking).
#include "viewer/viewer_impl.h"

#include <cmath>

namespace hwm::app {

namespace {
// Möller-Trumbore; returns the ray parameter or -1.
double ray_triangle(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a, p = cross(d, e2);
  const double det = dot(e1, p);
  if (std::abs(det) < 1e-300) return -1;
  const double inv = 1 / det;
  const Vec3 t = o - a;
  const double u = dot(t, p) * inv;
  if (u < 0 || u > 1) return -1;
  const Vec3 q = cross(t, e1);
  const double v = dot(d, q) * inv;
  if (v < 0 || u + v > 1) return -1;
  return dot(e2, q) * inv;
}
}  // namespace

engine::RenderStyle Viewer::style_for(const Slot& s) const {
  engine::RenderStyle st;
  st.flat = flat_;
  st.wireframe = wireframe_;
  st.background = {0.16f, 0.17f, 0.20f, 1.0f};
  st.scalars = !s.map.empty() && s.map != "none";
  st.colormap = s.map == "authentication" ? engine::Colormap::kAuthentication : colormap_;
  st.range = range_used_;
  if (s.map == "authentication") st.range = engine::kAuthRange;
  st.colorbar = colorbar_;
  st.colorbar_title = map_title(s.map);
  return st;
}

void Viewer::sync_slot(Slot& s, int version) {
  Version& v = versions_[version];
  if (!v.mesh) return;
  if (s.version != version || s.generation != v.generation) {
    upload_mesh(*s.renderer, *v.mesh);
    s.uploaded_vertices = v.mesh->num_vertices();
    s.version = version;
    s.generation = v.generation;
    s.map.clear();
    s.field_generation = -1;
  }
  const std::string want = v.fields.count(map_) ? map_ : "none";
  if (s.map != want || s.field_generation != v.generation || range_dirty_) {
    if (want == "none") s.renderer->clear_scalars();
    else if (s.map != want || s.field_generation != v.generation) s.renderer->set_scalars(v.fields[want]);
    s.map = want;
    s.field_generation = v.generation;
    if (want != "none" && want != "authentication") range_used_ = range_.resolve(v.fields[want]);
  }
}

void Viewer::draw_scene(int w, int h) {
  const int n = side_by_side_ ? 2 : 1;
  const int versions[2] = {left_version_, right_version_};
  for (int i = 0; i < n; ++i) sync_slot(slots_[i], versions[i]);
  range_dirty_ = false;
  if (fit_pending_ && slots_[0].renderer->has_mesh()) {
    const auto lo = slots_[0].renderer->bbox_min(), hi = slots_[0].renderer->bbox_max();
    camera_.fit({lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]});
    fit_pending_ = false;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, w, h);
  glClearColor(0.16f, 0.17f, 0.20f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  const int x0 = panel_width_, vw = std::max(1, (w - x0) / n);
  for (int i = 0; i < n; ++i) {
    Slot& s = slots_[i];
    if (s.version < 0 || !versions_[s.version].mesh) continue;
    const engine::RenderStyle st = style_for(s);
    s.renderer->draw(camera_, st, x0 + i * vw, 0, vw, h);
    if (st.scalars && st.colorbar) {
      const engine::Image& bar = s.renderer->colorbar_image(st, std::min(h, vw) / 2);
      s.renderer->draw_overlay(bar, x0 + (i + 1) * vw - bar.width - 10, (h - bar.height) / 2, w, h);
    }
  }
  viewport_[0] = x0, viewport_[1] = 0, viewport_[2] = vw * n, viewport_[3] = h;
}

void Viewer::screenshot(const std::string& path, int w, int h) {
  try {
    Slot& s = slots_[0];
    const engine::Image img = s.renderer->render_offscreen(camera_, style_for(s), w, h, transparent_);
    engine::write_png(img, path);
    log("screenshot " + path);
  } catch (const std::exception& e) {
    log_error(e.what());
  }
}

void Viewer::set_range_mode(engine::ScalarRange::Mode mode) {
  if (mode == engine::ScalarRange::Mode::kFixed && range_.mode != mode) {
    range_.lo = range_used_[0];
    range_.hi = range_used_[1];
  }
  range_.mode = mode;
  range_dirty_ = true;
}

void Viewer::handle_mouse() {
  ImGuiIO& io = ImGui::GetIO();
  if (io.WantCaptureMouse) return;
  const ImVec2 m = io.MousePos;
  const int n = side_by_side_ ? 2 : 1;
  const float vw = static_cast<float>(viewport_[2]) / n;
  if (vw <= 0 || m.x < viewport_[0]) return;
  const float lx = std::fmod(m.x - viewport_[0], vw);
  const glm::vec2 ndc(lx / vw * 2 - 1, 1 - m.y / viewport_[3] * 2);
  if (ImGui::IsMouseClicked(0) && (picking_ || io.KeyShift)) {
    pick(ndc, vw / viewport_[3]);
    return;
  }
  if (ImGui::IsMouseDragging(0)) {
    const ImVec2 d = io.MouseDelta;
    const glm::vec2 prev(ndc.x - d.x / vw * 2, ndc.y + d.y / viewport_[3] * 2);
    camera_.rotate(prev, ndc);
  }
  if (ImGui::IsMouseDragging(1) || ImGui::IsMouseDragging(2))
    camera_.pan({io.MouseDelta.x / vw * 2, -io.MouseDelta.y / viewport_[3] * 2}, vw / viewport_[3]);
  if (io.MouseWheel != 0) camera_.zoom(std::pow(1.1f, io.MouseWheel));
}

void Viewer::pick(const glm::vec2& ndc, float aspect) {
  const int version = left_version_;
  if (!versions_[version].mesh) return;
  const Mesh& mesh = *versions_[version].mesh;
  const glm::mat4 inv = glm::inverse(camera_.projection(aspect) * camera_.view());
  glm::vec4 a = inv * glm::vec4(ndc, -1, 1), b = inv * glm::vec4(ndc, 1, 1);
  a /= a.w, b /= b.w;
  const Vec3 o{a.x, a.y, a.z}, d = normalized(Vec3{b.x - a.x, b.y - a.y, b.z - a.z});
  double best = INFINITY;
  int face = -1;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Tri& t = mesh.faces[f];
    const double s = ray_triangle(o, d, mesh.points[t[0]], mesh.points[t[1]], mesh.points[t[2]]);
    if (s > 0 && s < best) best = s, face = f;
  }
  if (face < 0) return;
  const Vec3 hit = o + d * best;
  int v = mesh.faces[face][0];
  for (int k : mesh.faces[face])
    if (norm2(mesh.points[k] - hit) < norm2(mesh.points[v] - hit)) v = k;
  attack_.region.center = v;
  attack_.region.vertices.clear();
  if (!(attack_.region.radius > 0)) attack_.region.radius = 0.1 * bounding_box(mesh.points).diagonal();
  picking_ = false;
  log("local attack centre: vertex " + std::to_string(v));
}

}  // namespace hwm::app
