// The 3D view: what each viewport shows, the colour bar, screenshots, the mouse (camera and picking).
#include "viewer/viewer_impl.h"

#include <cmath>

#include "engine/colorbar.h"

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
  st.background = {background_[0], background_[1], background_[2], 1.0f};
  st.base_color = base_color_;
  st.headlight = headlight_;
  st.scalars = !s.map.empty() && s.map != "none" && !is_color_map(s.map);
  st.colors = is_color_map(s.map);
  st.colormap = s.map == "authentication" ? engine::Colormap::kAuthentication : colormap_;
  st.range = range_used_;
  if (s.map == "authentication") st.range = engine::kAuthRange;
  st.colorbar = colorbar_ && !st.colors;
  st.colorbar_title = map_title(s.map);
  st.colorbar_unit = map_unit(s.map);
  return st;
}

void Viewer::sync_slot(Slot& s, int version) {
  Version& v = versions_[version];
  if (!v.mesh) return;
  if (s.version != version || s.generation != v.generation) {
    upload_mesh(*s.renderer, *v.mesh);
    // A large mesh of the loaded connectivity gets the proxy for camera moves.
    if (v.mesh->faces.size() > kProxyAbove && loaded_ && loaded_->hierarchy && loaded_->semiregular &&
        same_connectivity(*v.mesh)) {
      const std::shared_ptr<const Hierarchy>& h = loaded_->hierarchy;
      if (proxy_of_.owner_before(h) || h.owner_before(proxy_of_) || proxy_of_.expired()) {
        proxy_ = coarse_proxy(*h, kProxyFaces);
        proxy_of_ = h;
      }
      if (!proxy_.empty()) s.renderer->set_proxy(proxy_);
    }
    s.uploaded_vertices = v.mesh->num_vertices();
    s.version = version;
    s.generation = v.generation;
    s.map.clear();
    s.field_generation = -1;
  }
  const std::string want = v.fields.count(map_) ? map_ : "none";
  if (s.map != want || s.field_generation != v.generation || range_dirty_) {
    if (want == "none") {
      s.renderer->clear_scalars();
      s.renderer->clear_colors();
    } else if (s.map != want || s.field_generation != v.generation) {
      if (is_color_map(want)) {
        s.renderer->clear_scalars();
        s.renderer->set_colors(v.fields[want]);
      } else {
        s.renderer->clear_colors();
        s.renderer->set_scalars(v.fields[want]);
      }
    }
    s.map = want;
    s.field_generation = v.generation;
    if (want != "none" && want != "authentication" && !is_color_map(want)) range_used_ = range_.resolve(v.fields[want]);
  }
}

// The 3D area right of the panel, one part per shown version; in each, the mesh's viewport and, when a map
// is shown with its colour bar, a strip at the right for the bar (it never covers the mesh).
void Viewer::layout_slots(int w, int h) {
  const int n = side_by_side_ ? 2 : 1;
  const int x0 = std::min(panel_width_, std::max(0, w - 64)), vw = std::max(1, (w - x0) / n);
  layout_.assign(n, SlotLayout{});
  // The widest strip any part's bar needs is kept in every part, so that side by side both meshes have
  // viewports of one size, and so one scale, whether or not the other part shows a bar.
  int strip = 0;
  for (int i = 0; i < n; ++i) {
    SlotLayout& l = layout_[i];
    const Slot& s = slots_[i];
    l.area = {x0 + i * vw, 0, vw, h};
    l.mesh = l.area;
    l.version = s.version;
    if (s.version < 0 || !versions_[s.version].mesh) continue;
    const std::string& what = versions_[s.version].description;
    l.label = !side_by_side_ ? "" : what.empty() || what == kVersionNames[s.version] ? kVersionNames[s.version]
                                                                                      : std::string(kVersionNames[s.version]) + ": " + what;
    const engine::RenderStyle st = style_for(s);
    if (st.scalars && st.colorbar) {
      // A narrow part (side by side on a small window) takes the bar with smaller text before going without.
      // The bar's text follows the UI scale (a high-DPI screen's panels and bars read alike).
      const int base = std::max(1, static_cast<int>(std::lround((std::min(h, vw) / 2 >= 900 ? 3 : 2) * ui_scale_)));
      for (int text_scale : {base, 1}) {
        const engine::Image& bar = s.renderer->colorbar_image(st, std::min(h, vw) / 2, text_scale);
        if (bar.width + 20 >= vw / 2) continue;
        strip = std::max(strip, bar.width + 20);
        l.bar = {l.area[0] + vw - bar.width - 10, (h - bar.height) / 2, bar.width, bar.height};
        l.bar_shown = true;
        l.bar_text_scale = text_scale;
        break;
      }
    }
  }
  for (SlotLayout& l : layout_) l.mesh[2] = vw - strip;
}

void Viewer::draw_scene(int w, int h) {
  const int n = side_by_side_ ? 2 : 1;
  const int versions[2] = {left_version_, right_version_};
  for (int i = 0; i < n; ++i) sync_slot(slots_[i], versions[i]);
  range_dirty_ = false;
  layout_slots(w, h);
  if (fit_pending_ && slots_[0].renderer->has_mesh()) {
    const auto lo = slots_[0].renderer->bbox_min(), hi = slots_[0].renderer->bbox_max();
    const auto& m = layout_.front().mesh;
    camera_.fit({lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}, static_cast<float>(m[2]) / std::max(1, m[3]));
    fit_pending_ = false;
  }
  const bool coarse = moving_frames_ > 0;
  if (moving_frames_ > 0) --moving_frames_;
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  glViewport(0, 0, w, h);
  glClearColor(background_[0], background_[1], background_[2], 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  for (int i = 0; i < n; ++i) {
    Slot& s = slots_[i];
    const SlotLayout& l = layout_[i];
    if (s.version < 0 || !versions_[s.version].mesh) continue;
    const engine::RenderStyle st = style_for(s);
    // The last picture again while nothing it shows changed: idle frames and panel work cost the UI only.
    // While the camera moves, a large semiregular mesh is drawn at a coarser level over the same vertices.
    if (s.renderer->draw_cached(camera_, st, l.mesh[0], h - l.mesh[1] - l.mesh[3], l.mesh[2], l.mesh[3], w, h, coarse)) {
      ++scene_draws_;
      if (coarse && s.renderer->has_proxy()) ++coarse_draws_;
    }
    if (l.bar_shown) {
      const engine::Image& bar = s.renderer->colorbar_image(st, std::min(h, l.area[2]) / 2, l.bar_text_scale);
      s.renderer->draw_overlay(bar, l.bar[0], l.bar[1], w, h);
    }
  }
  viewport_[0] = layout_.front().area[0], viewport_[1] = 0, viewport_[2] = layout_.front().area[2] * n, viewport_[3] = h;
}

std::optional<std::array<float, 2>> Viewer::project(const SlotLayout& l, const Vec3& p) const {
  const float aspect = static_cast<float>(l.mesh[2]) / std::max(1, l.mesh[3]);
  const glm::vec4 c = camera_.projection(aspect) * camera_.view() * glm::vec4(p.x, p.y, p.z, 1);
  if (!(c.w > 0)) return std::nullopt;
  const float x = c.x / c.w, y = c.y / c.w;
  if (std::abs(x) > 1 || std::abs(y) > 1) return std::nullopt;
  return std::array<float, 2>{l.mesh[0] + (x + 1) / 2 * l.mesh[2], l.mesh[1] + (1 - y) / 2 * l.mesh[3]};
}

// Drawn by ImGui over the 3D view (so the window's screenshots show them): each part's label in side-by-side
// mode, the picked vertex (a ring) and the local attack's centre (a cross) wherever their version is shown.
void Viewer::draw_overlays() {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  for (const SlotLayout& l : layout_) {
    if (!l.label.empty()) {
      const ImVec2 at(static_cast<float>(l.area[0] + 12), 10);
      dl->AddRectFilled(ImVec2(at.x - 4, at.y - 2), ImVec2(at.x + ImGui::CalcTextSize(l.label.c_str()).x + 4, at.y + ImGui::GetFontSize() + 2),
                        IM_COL32(0, 0, 0, 150), 3);
      dl->AddText(at, IM_COL32(235, 235, 240, 255), l.label.c_str());
    }
    if (l.version < 0 || !versions_[l.version].mesh) continue;
    const Mesh& m = *versions_[l.version].mesh;
    if (picked_.vertex >= 0 && picked_.version == l.version && picked_.vertex < m.num_vertices())
      if (auto q = project(l, m.points[picked_.vertex])) {
        dl->AddCircle(ImVec2((*q)[0], (*q)[1]), 8, IM_COL32(0, 0, 0, 255), 24, 4);
        dl->AddCircle(ImVec2((*q)[0], (*q)[1]), 8, IM_COL32(255, 230, 40, 255), 24, 2);
      }
    const int c = attack_.region.center;
    if (c >= 0 && c < m.num_vertices() && (l.version == kWatermarked || l.version == kOriginal || l.version == kAttacked))
      if (auto q = project(l, m.points[c])) {
        const float x = (*q)[0], y = (*q)[1];
        for (auto [col, wd] : {std::pair{IM_COL32(0, 0, 0, 255), 4.0f}, std::pair{IM_COL32(60, 220, 255, 255), 2.0f}}) {
          dl->AddLine(ImVec2(x - 9, y), ImVec2(x + 9, y), col, wd);
          dl->AddLine(ImVec2(x, y - 9), ImVec2(x, y + 9), col, wd);
        }
      }
  }
}

// What the 3D area shows, `scale` times its size on screen: the same parts, the same viewports (so the same
// framing), the colour bars and labels, rendered offscreen.
engine::Image Viewer::compose_shot(int scale) {
  if (layout_.empty()) throw Error("nothing is shown yet");
  const int total_w = (layout_.back().area[0] + layout_.back().area[2] - layout_.front().area[0]) * scale;
  const int total_h = layout_.front().area[3] * scale;
  if (total_w > 16384 || total_h > 16384) throw Error("a screenshot at scale " + std::to_string(scale) + " would be " +
                                                      std::to_string(total_w) + " x " + std::to_string(total_h) + " pixels (at most 16384)");
  auto byte = [](float c) { return static_cast<std::uint8_t>(std::lround(255 * std::clamp(c, 0.0f, 1.0f))); };
  const std::uint8_t bg[4] = {byte(background_[0]), byte(background_[1]), byte(background_[2]),
                              static_cast<std::uint8_t>(transparent_ ? 0 : 255)};
  engine::Image img(total_w, total_h);
  img.fill_rect(0, 0, total_w, total_h, bg);
  const int ox = layout_.front().area[0];
  for (size_t i = 0; i < layout_.size(); ++i) {
    const SlotLayout& l = layout_[i];
    Slot& s = slots_[i];
    if (l.version < 0 || !versions_[l.version].mesh) continue;
    engine::RenderStyle st = style_for(s);
    st.colorbar = false;
    const engine::Image mesh = s.renderer->render_offscreen(camera_, st, l.mesh[2] * scale, l.mesh[3] * scale, transparent_);
    img.blend(mesh, (l.mesh[0] - ox) * scale, l.mesh[1] * scale);
    if (l.bar_shown) {
      const engine::Image bar = engine::make_colorbar(st.colormap, st.range[0], st.range[1], st.colorbar_title, l.bar[3] * scale,
                                                      l.bar_text_scale * scale, map_unit(s.map));
      img.blend(bar, (l.bar[0] - ox) * scale, (l.area[3] * scale - bar.height) / 2);
    }
    if (!l.label.empty()) {
      const std::uint8_t ink[4] = {235, 235, 240, 255}, box[4] = {0, 0, 0, 150};
      const int x = (l.area[0] - ox + 12) * scale, y = 10 * scale;
      engine::Image tag(engine::text_width(l.label, 2 * scale) + 8 * scale, 18 * scale);
      tag.fill_rect(0, 0, tag.width, tag.height, box);
      engine::draw_text(tag, 4 * scale, 2 * scale, l.label, ink, 2 * scale);
      img.blend(tag, x, y);
    }
  }
  return img;
}

void Viewer::shot(const std::string& path, int scale) {
  try {
    const engine::Image img = compose_shot(std::clamp(scale, 1, 8));
    engine::write_png(img, path);
    std::error_code ec;
    const fs::path full = fs::absolute(path, ec);
    log("screenshot " + (ec ? path : full.lexically_normal().string()) + " (" + std::to_string(img.width) + " x " +
        std::to_string(img.height) + ")");
  } catch (const std::exception& e) {
    log_error(e.what());
  }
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

// Whether `m` has the loaded mesh's connectivity (so its hierarchy, places and proxy apply to it).
bool Viewer::same_connectivity(const Mesh& m) const { return loaded_ && hwm::same_connectivity(loaded_->mesh, m); }

// Left drag rotates, right or middle drag pans, the wheel zooms. A click without a drag on a mesh picks its
// nearest vertex for the readout; with shift, or after Pick in the Attack panel, it also sets the local
// attack's centre.
void Viewer::handle_mouse() {
  ImGuiIO& io = ImGui::GetIO();
  if (io.WantCaptureMouse) return;
  const ImVec2 m = io.MousePos;
  const SlotLayout* l = slot_at(m.x, m.y);
  if (!l) return;
  const float vw = static_cast<float>(l->mesh[2]), vh = static_cast<float>(l->mesh[3]);
  const glm::vec2 ndc((m.x - l->mesh[0]) / vw * 2 - 1, 1 - (m.y - l->mesh[1]) / vh * 2);
  if (ImGui::IsMouseReleased(0) && io.MouseDragMaxDistanceSqr[0] < 9) {
    pick_at(m.x, m.y, picking_ || io.KeyShift);
    return;
  }
  const bool moved = io.MouseDelta.x != 0 || io.MouseDelta.y != 0;
  if (ImGui::IsMouseDragging(0)) {
    const ImVec2 d = io.MouseDelta;
    const glm::vec2 prev(ndc.x - d.x / vw * 2, ndc.y + d.y / vh * 2);
    camera_.rotate(prev, ndc);
    if (moved) moving_frames_ = std::max(moving_frames_, 1);
  }
  if (ImGui::IsMouseDragging(1) || ImGui::IsMouseDragging(2)) {
    camera_.pan({io.MouseDelta.x / vw * 2, -io.MouseDelta.y / vh * 2}, vw / vh);
    if (moved) moving_frames_ = std::max(moving_frames_, 1);
  }
  if (io.MouseWheel != 0) {
    camera_.zoom(std::pow(1.1f, io.MouseWheel));
    moving_frames_ = std::max(moving_frames_, 1);
  }
}

const Viewer::SlotLayout* Viewer::slot_at(float x, float y) const {
  for (const SlotLayout& l : layout_)
    if (x >= l.mesh[0] && x < l.mesh[0] + l.mesh[2] && y >= l.mesh[1] && y < l.mesh[1] + l.mesh[3]) return &l;
  return nullptr;
}

// The ray through window pixel (x, y) of the part it falls in, against that part's mesh.
bool Viewer::pick_at(float x, float y, bool set_centre) {
  const SlotLayout* l = slot_at(x, y);
  if (!l || l->version < 0 || !versions_[l->version].mesh) return false;
  const Mesh& mesh = *versions_[l->version].mesh;
  const glm::vec2 ndc((x - l->mesh[0]) / l->mesh[2] * 2 - 1, 1 - (y - l->mesh[1]) / l->mesh[3] * 2);
  const float aspect = static_cast<float>(l->mesh[2]) / std::max(1, l->mesh[3]);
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
  if (face < 0) return false;
  const Vec3 hit = o + d * best;
  int v = mesh.faces[face][0];
  for (int k : mesh.faces[face])
    if (norm2(mesh.points[k] - hit) < norm2(mesh.points[v] - hit)) v = k;
  pick_vertex(l->version, v, set_centre);
  return true;
}

void Viewer::pick_vertex(int version, int vertex, bool set_centre) {
  if (!versions_[version].mesh) throw Error(std::string("no ") + kVersionNames[version] + " mesh to pick on");
  const Mesh& mesh = *versions_[version].mesh;
  if (vertex < 0 || vertex >= mesh.num_vertices())
    throw Error("vertex " + std::to_string(vertex) + " is out of range (the mesh has " + std::to_string(mesh.num_vertices()) +
                " vertices)");
  picked_ = {version, vertex};
  log("picked vertex " + std::to_string(vertex) + " of the " + kVersionNames[version] + " mesh");
  if (!set_centre) return;
  attack_.region.center = vertex;
  attack_.region.vertices.clear();
  if (!(attack_.region.radius > 0)) attack_.region.radius = 0.1 * bounding_box(mesh.points).diagonal();
  picking_ = false;
  log("local attack centre: vertex " + std::to_string(vertex));
}

// The picked vertex's readout: id, position, level and the WCV that places it, every map's value there, and
// on a verified version why the fragile mark calls it valid or invalid.
json Viewer::picked_json() {
  if (picked_.vertex < 0 || picked_.version < 0 || !versions_[picked_.version].mesh) return nullptr;
  const Version& v = versions_[picked_.version];
  if (picked_.vertex >= v.mesh->num_vertices()) return nullptr;
  const Vec3 p = v.mesh->points[picked_.vertex];
  json j = {{"version", kVersionNames[picked_.version]}, {"vertex", picked_.vertex}, {"position", {p.x, p.y, p.z}}};
  for (const auto& [name, field] : v.fields)
    if (picked_.vertex < static_cast<int>(field.size())) j["values"][name] = field[picked_.vertex];
  // The level needs the hierarchy of this connectivity: the loaded mesh's, shared by the original, the
  // watermarked and a geometrically attacked mesh.
  const bool shared = loaded_ && loaded_->hierarchy && picked_.version <= kAttacked && same_connectivity(*v.mesh);
  if (shared && loaded_->semiregular) {
    if (places_generation_ != versions_[kOriginal].generation) {
      places_ = vertex_places(*loaded_->hierarchy);
      places_generation_ = versions_[kOriginal].generation;
    }
    const VertexPlace& vp = places_[picked_.vertex];
    j["level"] = vp.level;
    const int J = loaded_->hierarchy->num_levels();
    std::string carries;
    if (vp.wcv_level < 0) carries = "a base vertex (level " + std::to_string(J) + ")";
    else {
      carries = "the odd point of edge " + std::to_string(vp.wcv_edge) + " of level " + std::to_string(vp.wcv_level);
      if (vp.wcv_level == J) carries += " (the robust mark's level)";
      if (vp.wcv_level == 1) carries += " (the fragile mark's level)";
      j["wcv"] = {{"level", vp.wcv_level}, {"edge", vp.wcv_edge}};
    }
    j["place"] = carries;
  }
  if (v.check && shared) {
    try {
      const FragileVerification& f = v.check->extraction.fragile;
      // Only level 1 decides the fragile mark, and the first decomposition is the same however deep the
      // analysis goes: one level is enough.
      AnalysisOptions one_level;
      one_level.max_levels = 1;
      const Hierarchy h = analyze(*v.mesh, one_level);
      const FragileVertexReason r = explain_fragile_vertex(h, f, picked_.vertex);
      j["authentication"] = {{"valid", r.valid}, {"structure_lost", r.lost}, {"why", r.text},
                             {"failing_edges", r.failing_edges.size()}, {"deciding_edges", r.deciding_edges}};
    } catch (const std::exception& e) {
      j["authentication"] = {{"why", e.what()}};
    }
  } else if (v.check && v.check->extraction.fragile.vertex_valid.size() == static_cast<size_t>(v.mesh->num_vertices())) {
    const FragileVertexReason r = explain_fragile_vertex(Hierarchy{}, v.check->extraction.fragile, picked_.vertex);
    j["authentication"] = {{"valid", r.valid}, {"structure_lost", r.lost}, {"why", r.text}};
  }
  return j;
}

void Viewer::view_preset(const std::string& name) {
  static const std::map<std::string, std::pair<float, float>> presets = {
      {"front", {0, 0}}, {"back", {180, 0}}, {"left", {90, 0}}, {"right", {-90, 0}}, {"top", {0, 90}}, {"bottom", {0, -90}}};
  const auto it = presets.find(name);
  if (it == presets.end()) throw InvalidParameter("unknown view preset \"" + name + "\" (front, back, left, right, top, bottom)");
  camera_ = engine::Camera{};
  camera_.orbit(it->second.first, it->second.second);
  fit_pending_ = true;
}

}  // namespace hwm::app
