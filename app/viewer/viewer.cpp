#include "viewer/viewer.h"

#include <glad/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <unistd.h>

#include "cli/attack_params.h"
#include "core/error.h"
#include "core/stopwatch.h"
#include "engine/renderer.h"
#include "engine/window.h"
#include "io/atomic_file.h"
#include "io/mesh_io.h"
#include "remesh/remesher.h"
#include "render/scene.h"
#include "session/session.h"
#include "viewer/file_browser.h"
#include "viewer/param_fields.h"
#include "viewer/script.h"
#include "viewer/job_runner.h"

namespace hwm::app {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string default_mesh_path() {
  // The source tree's assets (the executable lives in build*/app/), or HWM_ASSETS_DIR when set.
  if (const char* d = std::getenv("HWM_ASSETS_DIR")) return std::string(d) + "/bunny_semiregular.off";
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  for (fs::path p = exe.parent_path(); !p.empty() && p != p.root_path(); p = p.parent_path())
    if (fs::exists(p / "assets/bunny_semiregular.off")) return (p / "assets/bunny_semiregular.off").string();
  return "assets/bunny_semiregular.off";
}

namespace {

enum VersionId { kOriginal = 0, kWatermarked = 1, kAttacked = 2, kReference = 3, kAligned = 4 };
// kReference and kAligned hold an informed extraction's reference (with its distance and erased maps) and the
// suspect moved onto it (docs/informed.md).

struct Version {
  std::optional<Mesh> mesh;
  std::map<std::string, std::vector<float>> fields;
  std::optional<Checked> check;
  std::vector<std::uint8_t> region;
  std::string description;
  int generation = 0;  // bumped when the mesh changes, so renderers re-upload
};

struct Slot {  // one viewport's renderer and what it holds
  std::unique_ptr<engine::MeshRenderer> renderer;
  int version = -1, generation = -1;
  std::string map;
  int field_generation = -1;
  int uploaded_vertices = 0;  // of the mesh in the renderer's buffers (the script report's "shown")
};

std::deque<std::string> g_dropped;
void on_drop(GLFWwindow*, int count, const char** paths) {
  for (int i = 0; i < count; ++i) g_dropped.push_back(paths[i]);
}

void tooltip(const char* text) {
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", text);
}

bool input_double(const char* label, double* v, const char* help, double step = 0, const char* fmt = "%.6g") {
  const bool changed = ImGui::InputDouble(label, v, step, step * 10, fmt);
  tooltip(help);
  return changed;
}

bool input_text(const char* label, std::string* v, const char* help) {
  char buf[1024];
  std::snprintf(buf, sizeof buf, "%s", v->c_str());
  const bool changed = ImGui::InputText(label, buf, sizeof buf);
  if (changed) *v = buf;
  tooltip(help);
  return changed;
}

bool input_int(const char* label, int* v, const char* help) {
  const bool changed = ImGui::InputInt(label, v);
  tooltip(help);
  return changed;
}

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

class Viewer {
 public:
  // `script`: the --script actions, read and checked by run_viewer before any window opens (null: none).
  Viewer(const ViewerOptions& o, json script)
      : options_(o), window_(o.width, o.height, "hwm"), script_(std::move(script)) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window_.handle(), true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    glfwSetDropCallback(window_.handle(), on_drop);
    for (Slot& s : slots_) s.renderer = std::make_unique<engine::MeshRenderer>();
    open(o.file.empty() ? default_mesh_path() : o.file);
  }

  ~Viewer() {
    runner_.cancel();
    runner_.wait();
    for (Slot& s : slots_) s.renderer.reset();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }

  int run() {
    while (!window_.should_close() && !quit_) {
      const auto t0 = std::chrono::steady_clock::now();
      if (runner_.busy() || script_active()) glfwPollEvents();
      else glfwWaitEventsTimeout(0.05);
      while (!g_dropped.empty()) {
        open(g_dropped.front());
        g_dropped.pop_front();
      }
      handle_status(runner_.poll());
      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();
      draw_ui();
      ImGui::Render();
      int w = 0, h = 0;
      window_.framebuffer_size(w, h);
      draw_scene(w, h);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
      run_script(w, h);  // after drawing, so screenshots see this frame
      window_.swap();
      ++frames_;
      const double ms = ms_since(t0);
      if (runner_.busy()) {
        ++frames_busy_;
        max_busy_frame_ms_ = std::max(max_busy_frame_ms_, ms);
      }
      frame_ms_ = 0.9 * frame_ms_ + 0.1 * ms;
      if (frames_ > 5 && !runner_.busy()) idle_ms_.push_back(ms);
    }
    write_script_report();
    return script_failed_ ? 1 : 0;
  }

 private:
  // ---------------------------------------------------------------- jobs
  void open(const std::string& path) {
    const WatermarkParams params = params_for_next_mesh();
    const bool started = runner_.start("load " + path, [this, path, params](Progress& p) -> JobRunner::Commit {
      auto loaded = std::make_shared<LoadedMesh>(load_mesh_file(path, params, p));
      return [this, loaded] {
        loaded_ = loaded;
        for (Version& v : versions_) v = Version{};
        informed_.reset();
        versions_[kOriginal].mesh = loaded->mesh;
        versions_[kOriginal].description = fs::path(loaded->path).filename().string();
        // A fresh number from the viewer's counter: the reset above put every version's back to 0, so a
        // per-version increment gave the new mesh the previous one's number and it was never uploaded.
        versions_[kOriginal].generation = ++generation_;
        // The local attack's region belongs to the previous mesh (its vertex ids mean nothing here).
        attack_.region = Region{};
        fields_.reset();
        left_version_ = kOriginal;
        right_version_ = kOriginal;
        map_ = "none";
        fit_pending_ = true;
        recent_.add(loaded->path);
        window_.set_title("hwm - " + loaded->path);
        log("loaded " + loaded->path + (loaded->semiregular ? "" : " (not semiregular: " + loaded->stats.reason + ")"));
        if (!loaded->semiregular) show_remesh_hint_ = true;
        choose_levels();
      };
    });
    if (!started) log_error("a job is running; wait or cancel it before opening " + path);
  }

  // The parameters a newly loaded or remeshed mesh is analysed with: a depth chosen automatically for the
  // previous mesh does not limit the next one.
  WatermarkParams params_for_next_mesh() const {
    WatermarkParams p = settings_.params.wm;
    if (levels_auto_) p.max_levels = -1;
    return p;
  }

  // With "max levels" on auto (-1), stops the analysis at the coarsest level that still has room for the
  // robust payload (the bundled bunny has 12 edges at J = 6 but 192 at level 4).
  void choose_levels() {
    WatermarkParams& w = settings_.params.wm;
    if (levels_auto_) w.max_levels = -1;  // chosen for the previous mesh: choose again
    levels_auto_ = false;
    if (!loaded_ || !loaded_->semiregular || w.max_levels >= 0 || !settings_.robust) return;
    const int bits = static_cast<int>(4 * settings_.robust_hex.size());
    const auto& lv = loaded_->stats.per_level;
    for (int j = static_cast<int>(lv.size()) - 1; j >= 1; --j)
      if (lv[j].edges >= bits) {
        if (j < static_cast<int>(lv.size()) - 1) {
          w.max_levels = j;
          levels_auto_ = true;
          log("max levels set to " + std::to_string(j) + ": level " + std::to_string(j) + " is the coarsest with at least " +
              std::to_string(bits) + " edges for the robust payload");
        }
        return;
      }
  }

  void embed() {
    if (!loaded_ || !loaded_->semiregular) return log_error("load a semiregular mesh first");
    const Settings s = settings_;
    const Mesh original = loaded_->mesh;
    const bool perceptual = perceptual_;
    runner_.start("embed", [this, s, original, perceptual](Progress& p) -> JobRunner::Commit {
      auto e = std::make_shared<Embedded>(embed_mesh(original, s, p));
      auto c = std::make_shared<Checked>(check_mesh(e->mesh, s, p));
      auto d = std::make_shared<Distortion>(measure_distortion(original, e->mesh, perceptual, p));
      return [this, e, c, d] {
        Version& w = versions_[kWatermarked];
        w = Version{};
        w.mesh = e->mesh;
        w.fields = displacement_maps(e->report);
        w.fields["authentication"] = c->invalid;
        if (!d->msdm_local.empty()) w.fields["msdm"] = d->msdm_local;
        w.check = *c;
        w.description = "watermarked";
        w.generation = ++generation_;
        versions_[kOriginal].fields = w.fields;
        versions_[kOriginal].fields.erase("authentication");
        versions_[kOriginal].fields.erase("msdm");
        versions_[kAttacked] = Version{};
        attack_distortion_.reset();
        embed_distortion_ = *d;
        report_ = e->report;
        embed_ms_ = e->ms;
        left_version_ = kWatermarked;
        if (map_ == "none") map_ = "total";
        log("embedded in " + std::to_string(static_cast<int>(e->ms)) + " ms; max displacement " +
            std::to_string(e->report.total_displacement.max) + "; " + distortion_text(*d));
      };
    });
  }

  void attack() {
    const int src = versions_[kWatermarked].mesh ? kWatermarked : kOriginal;
    if (!versions_[src].mesh) return log_error("load a mesh first");
    const Mesh mesh = *versions_[src].mesh;
    const AttackOptions a = attack_;
    const Settings s = settings_;
    const bool marked = versions_[kWatermarked].mesh.has_value();
    const bool perceptual = perceptual_;
    runner_.start("attack", [this, mesh, a, s, marked, perceptual](Progress& p) -> JobRunner::Commit {
      auto r = std::make_shared<AttackResult>(apply_attacks(mesh, a, p));
      auto d = std::make_shared<Distortion>(measure_distortion(mesh, r->mesh, perceptual, p));
      std::shared_ptr<Checked> c;
      std::string lost;
      if (marked) {
        try {
          c = std::make_shared<Checked>(check_mesh(r->mesh, s, p));
        } catch (const NotSemiregularError& e) {
          lost = e.what();
        }
      }
      return [this, r, d, c, a, lost] {
        Version& v = versions_[kAttacked];
        v = Version{};
        v.mesh = r->mesh;
        v.region = r->region;
        v.fields["distance"] = to_floats(d->distance.field_b);
        if (!d->msdm_local.empty()) v.fields["msdm"] = d->msdm_local;
        if (c) {
          v.fields["authentication"] = c->invalid;
          v.check = *c;
        }
        v.description = a.describe();
        v.generation = ++generation_;
        attack_distortion_ = *d;
        left_version_ = kAttacked;
        log("attacked: " + a.describe() + "; " + distortion_text(*d));
        if (!lost.empty()) log_error(lost);
      };
    });
  }

  void check(int version) {
    if (!versions_[version].mesh) return log_error(std::string("no ") + kVersionNames[version] + " mesh to check");
    const Mesh mesh = *versions_[version].mesh;
    const Settings s = settings_;
    runner_.start("extract", [this, mesh, s, version](Progress& p) -> JobRunner::Commit {
      auto c = std::make_shared<Checked>(check_mesh(mesh, s, p));
      return [this, c, version] {
        versions_[version].check = *c;
        versions_[version].fields["authentication"] = c->invalid;
        ++versions_[version].generation;
        log(std::string("extracted from the ") + kVersionNames[version] + " mesh: " +
            std::to_string(c->extraction.fragile.invalid_vertices) + " invalid vertices");
      };
    });
  }

  // Informed extraction of the mesh shown on the left against the reference file, or against the watermarked
  // mesh when no file is named; the reference and the aligned suspect become the last two versions.
  void check_informed_job(int version) {
    if (!versions_[version].mesh) return log_error(std::string("no ") + kVersionNames[version] + " mesh to read");
    if (reference_path_.empty() && !versions_[kWatermarked].mesh)
      return log_error("name a reference file (the owner's semiregular mesh) or embed first");
    const Mesh suspect = *versions_[version].mesh;
    const std::optional<Mesh> in_memory = versions_[kWatermarked].mesh;
    const std::string path = reference_path_;
    const Settings s = settings_;
    runner_.start("extract with reference", [this, suspect, in_memory, path, s](Progress& p) -> JobRunner::Commit {
      auto reference = std::make_shared<Mesh>(path.empty() ? *in_memory : read_mesh(path));
      auto c = std::make_shared<InformedCheck>(check_informed(suspect, *reference, s, p));
      return [this, c, reference, path] {
        informed_ = *c;
        const InformedExtraction& x = c->extraction;
        if (!x.matched) return log_error(x.mismatch);
        Version& r = versions_[kReference];
        r = Version{};
        r.mesh = *reference;
        r.fields["informed_distance"] = c->distance;
        r.fields["erased"] = c->erased;
        r.description = path.empty() ? "watermarked (reference)" : fs::path(path).filename().string();
        r.generation = ++generation_;
        Version& a = versions_[kAligned];
        a = Version{};
        a.mesh = c->aligned;
        a.description = "suspect aligned to the reference";
        a.generation = ++generation_;
        left_version_ = kReference;
        right_version_ = kAligned;
        side_by_side_ = true;
        map_ = "informed_distance";
        log("informed extraction: " + (x.robust ? std::string(x.robust->intact ? "intact" : "not intact") : x.robust_error) +
            ", RMS residual " + std::to_string(100 * x.registration.rms_residual) + "% of the diagonal, " +
            std::to_string(x.resampling.erased_count) + " vertices erased");
      };
    });
  }

  void draw_informed() {
    if (!informed_) return;
    const InformedExtraction& x = informed_->extraction;
    ImGui::Separator();
    ImGui::TextUnformatted("informed extraction (with the reference)");
    const Registration& g = x.registration;
    ImGui::Text("  registration: scale %.4g, RMS residual %.3g%% of the diagonal, overlap %.1f%%", g.transform.scale,
                100 * g.rms_residual, 100 * g.overlap);
    if (!x.matched) return ImGui::TextColored(ImVec4(1, 0.35f, 0.35f, 1), "  %s", x.mismatch.c_str());
    ImGui::Text("  %d reference vertices resampled, %d erased", x.resampling.by_ray + x.resampling.by_closest,
                x.resampling.erased_count);
    if (!x.robust) return ImGui::TextWrapped("  robust: %s", x.robust_error.c_str());
    ImGui::TextWrapped("  robust: %s%s", bits_to_hex(x.robust->bits).c_str(), x.robust->intact ? "  intact" : "  not intact");
    if (x.robust->correlation) ImGui::Text("  correlation %.3f, BER %.3f", *x.robust->correlation, *x.robust->ber);
    ImGui::Text("  %d of %d marked edges erased", x.robust->erased_edges, x.robust->edges_used);
  }

  // `overwrite`: the user confirmed (or the script said so); otherwise an existing file is not replaced.
  // ---------------------------------------------------------------- parameters (shared with the CLI)
  void save_params(const std::string& path) {
    try {
      const json j = cli::saved_params_json(settings_.params, report_ ? &report_->fragile_steps : nullptr);
      write_file_atomically(path, j.dump(2) + "\n");
      log("saved the parameters to " + path + " (no key)");
    } catch (const std::exception& e) {
      log_error(e.what());
    }
  }

  void load_params(const std::string& path) {
    try {
      ParameterSet next;  // a file holds a whole set: what it does not name is the default
      cli::params_from_file(path, next);
      settings_.params = next;
      fields_.reset();
      levels_auto_ = next.wm.max_levels < 0;
      if (levels_auto_) choose_levels();
      log("loaded the parameters of " + path);
    } catch (const std::exception& e) {
      log_error(e.what());
    }
  }

  void reset_params() {
    settings_.params = ParameterSet{};
    fields_.reset();
    levels_auto_ = true;
    choose_levels();
    log("parameters reset to their defaults");
  }

  // Shell-quoted for a POSIX shell.
  static std::string quoted(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  }

  // The options that differ from the defaults, from the parameter table, and the J in force.
  std::string cli_parameter_options() const {
    std::string o;
    const ParameterSet defaults;
    for (const ParamSpec& p : parameter_table()) {
      if (p.flag.empty() || parameter_text(settings_.params, p) == parameter_text(defaults, p)) continue;
      if (p.type == ParamSpec::Type::kBool) {
        if (p.key == "soft") o += settings_.params.wm.robust.soft ? " --soft-decoding" : " --hard-decoding";
        continue;
      }
      o += " --" + p.flag + " " + parameter_text(settings_.params, p);
    }
    // The J in force, always: the robust mark's level must be the one the embedding used.
    if (settings_.params.wm.max_levels < 0 && loaded_ && loaded_->semiregular)
      o += " --max-levels " + std::to_string(loaded_->stats.levels);
    return o;
  }

  std::pair<std::string, std::string> cli_commands() const {
    const std::string in = loaded_ ? loaded_->path : "IN.off";
    const std::string out = last_watermarked_file_.empty() ? "WATERMARKED.off" : last_watermarked_file_;
    std::string embed = "hwm embed " + quoted(in) + " " + quoted(out) + " --key " + quoted(settings_.key);
    if (settings_.robust) embed += " --robust " + settings_.robust_hex;
    if (settings_.high_capacity) embed += " --hc-text " + quoted(settings_.hc_text);
    if (settings_.fragile) embed += " --fragile";
    const std::string options = cli_parameter_options();
    std::string extract = "hwm extract " + quoted(out) + " --key " + quoted(settings_.key);
    if (settings_.robust) extract += " --robust-bits " + std::to_string(4 * settings_.robust_hex.size());
    return {embed + options, extract + options};
  }

  void copy_cli_commands() {
    const auto [embed, extract] = cli_commands();
    ImGui::SetClipboardText((embed + "\n" + extract + "\n").c_str());
    copied_commands_ = {{"embed", embed}, {"extract", extract}};
    log("copied to the clipboard:\n" + embed + "\n" + extract);
  }

  // "fixed" starts from the range shown now (it started at 0..1, which turned most maps one colour).
  void set_range_mode(engine::ScalarRange::Mode mode) {
    if (mode == engine::ScalarRange::Mode::kFixed && range_.mode != mode) {
      range_.lo = range_used_[0];
      range_.hi = range_used_[1];
    }
    range_.mode = mode;
    range_dirty_ = true;
  }

  void save(int version, const std::string& path, bool overwrite) {
    try {
      if (!versions_[version].mesh) throw Error("nothing to save");
      if (loaded_ && same_file(path, loaded_->path)) throw Error(path + ": refusing to overwrite the input file");
      if (!overwrite && fs::exists(path)) {
        if (script_active()) throw Error(path + " exists; the script's save needs \"overwrite\": true to replace it");
        overwrite_version_ = version;
        overwrite_path_ = path;
        return;
      }
      WriteOptions wo;
      wo.precision = settings_.params.wm.precision;
      write_mesh(*versions_[version].mesh, path, wo);
      if (version == kWatermarked) last_watermarked_file_ = path;
      log(std::string("saved the ") + kVersionNames[version] + " mesh to " + path);
    } catch (const std::exception& e) {
      log_error(e.what());
    }
  }

  void screenshot(const std::string& path, int w, int h) {
    try {
      Slot& s = slots_[0];
      const engine::Image img = s.renderer->render_offscreen(camera_, style_for(s), w, h, transparent_);
      engine::write_png(img, path);
      log("screenshot " + path);
    } catch (const std::exception& e) {
      log_error(e.what());
    }
  }

  void handle_status(const JobRunner::Status& st) {
    using K = JobRunner::Status::Kind;
    if (st.kind == K::kFailed) log_error(st.job + ": " + st.message);
    if (st.kind == K::kCancelled) log(st.message + "; the displayed meshes are unchanged");
  }

  void log(const std::string& m) {
    messages_.push_back({m, false});
    events_.push_back(m);
  }
  void log_error(const std::string& m) {
    messages_.push_back({m, true});
    events_.push_back("error: " + m);
    error_popup_ = m;
  }

  // ---------------------------------------------------------------- scene
  engine::RenderStyle style_for(const Slot& s) const {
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

  void sync_slot(Slot& s, int version) {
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

  void draw_scene(int w, int h) {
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

  // ---------------------------------------------------------------- keyboard (docs/viewer.md)
  struct Shortcut {
    const char* key;
    const char* what;
  };
  static constexpr Shortcut kShortcuts[] = {
      {"Ctrl+O", "open a mesh"},
      {"Ctrl+S", "save the mesh shown on the left"},
      {"F", "fit the camera to the mesh"},
      {"Home", "reset the camera (front view) and fit"},
      {"Space", "show the original or the watermarked mesh on the left"},
      {"0-9", "map: 0 none, 1 robust, 2 high_capacity, 3 fragile, 4 total, 5 authentication, 6 distance, 7 msdm, "
              "8 informed_distance, 9 erased"},
      {"W", "wireframe on / off"},
      {"F1", "this help"},
  };

  // None while a text field has the keyboard, so typing a value never triggers one.
  void handle_keys() {
    const ImGuiIO& io = ImGui::GetIO();
    if (io.WantTextInput) return;
    const bool ctrl = io.KeyCtrl;
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_O, false)) shortcut("ctrl+o");
    else if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_S, false)) shortcut("ctrl+s");
    else if (ctrl) return;
    if (ImGui::IsKeyPressed(GLFW_KEY_F, false)) shortcut("f");
    if (ImGui::IsKeyPressed(GLFW_KEY_HOME, false)) shortcut("home");
    if (ImGui::IsKeyPressed(GLFW_KEY_SPACE, false)) shortcut("space");
    if (ImGui::IsKeyPressed(GLFW_KEY_W, false)) shortcut("w");
    if (ImGui::IsKeyPressed(GLFW_KEY_F1, false)) shortcut("f1");
    for (int d = 0; d <= 9; ++d)
      if (ImGui::IsKeyPressed(GLFW_KEY_0 + d, false) || ImGui::IsKeyPressed(GLFW_KEY_KP_0 + d, false))
        shortcut(std::string(1, static_cast<char>('0' + d)));
  }

  void shortcut(const std::string& k) {
    if (k == "ctrl+o") {
      browser_save_ = -1;
      browser_.open(FileBrowser::Mode::kOpen, "Open mesh", loaded_ ? fs::path(loaded_->path).parent_path().string() : "");
    } else if (k == "ctrl+s") {
      if (!versions_[left_version_].mesh) return log_error("nothing to save");
      browser_save_ = left_version_;
      browser_.open(FileBrowser::Mode::kSave, std::string("Save the ") + kVersionNames[left_version_] + " mesh");
    } else if (k == "f") {
      fit_pending_ = true;
    } else if (k == "home") {
      camera_ = engine::Camera{};
      fit_pending_ = true;
    } else if (k == "space") {
      if (left_version_ != kOriginal) left_version_ = kOriginal;
      else if (versions_[kWatermarked].mesh) left_version_ = kWatermarked;
    } else if (k == "w") {
      wireframe_ = !wireframe_;
    } else if (k == "f1") {
      show_help_ = !show_help_;
    } else if (k.size() == 1 && k[0] >= '0' && k[0] <= '9' && k[0] - '0' < kMapCount) {
      map_ = kMapNames[k[0] - '0'];
    } else {
      throw InvalidParameter("unknown shortcut \"" + k + "\" (docs/viewer.md lists them)");
    }
  }

  void draw_help() {
    ImGui::SetNextWindowSize(ImVec2(560, 360), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowPos(ImVec2(static_cast<float>(panel_width_) + 20, 20), ImGuiCond_FirstUseEver);
    if (!ImGui::Begin("Help (F1)", &show_help_)) return ImGui::End();
    ImGui::TextUnformatted("Mouse");
    for (const char* line : {"left drag: rotate (arcball); right or middle drag: pan; wheel: zoom",
                             "shift+click on the mesh (or Pick in the Attack panel): the local attack's centre",
                             "drop a mesh file on the window: open it"}) {
      ImGui::Bullet();
      ImGui::TextWrapped("%s", line);
    }
    ImGui::Separator();
    ImGui::TextUnformatted("Keys (not while typing in a field)");
    if (ImGui::BeginTable("keys", 2, ImGuiTableFlags_SizingStretchProp)) {
      ImGui::TableSetupColumn("key", ImGuiTableColumnFlags_WidthFixed, 70);
      ImGui::TableSetupColumn("what", ImGuiTableColumnFlags_WidthStretch);
      for (const Shortcut& s : kShortcuts) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn(), ImGui::TextUnformatted(s.key);
        ImGui::TableNextColumn(), ImGui::TextWrapped("%s", s.what);
      }
      ImGui::EndTable();
    }
    ImGui::Separator();
    ImGui::TextWrapped("Every parameter's meaning and range: its field's tooltip, docs/parameters.md; the viewer: docs/viewer.md");
    ImGui::End();
  }

  void handle_mouse() {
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

  void pick(const glm::vec2& ndc, float aspect) {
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

  // ---------------------------------------------------------------- UI
  void draw_ui() {
    handle_mouse();
    handle_keys();
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(static_cast<float>(panel_width_), ImGui::GetIO().DisplaySize.y));
    ImGui::Begin("hwm", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                     ImGuiWindowFlags_NoScrollbar);
    draw_file_section();
    draw_job_section();  // above the scrolling part: a running job and Cancel stay in sight (issue 22, bug 4)
    ImGui::BeginChild("panels");
    if (ImGui::CollapsingHeader("Info", ImGuiTreeNodeFlags_DefaultOpen)) draw_info();
    if (ImGui::CollapsingHeader("Watermark", ImGuiTreeNodeFlags_DefaultOpen)) draw_watermark();
    if (ImGui::CollapsingHeader("Attack")) draw_attack();
    if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) draw_view();
    if (ImGui::CollapsingHeader("Results", ImGuiTreeNodeFlags_DefaultOpen)) draw_results();
    if (ImGui::CollapsingHeader("Messages", ImGuiTreeNodeFlags_DefaultOpen)) draw_messages();
    ImGui::EndChild();
    ImGui::End();
    if (show_help_) draw_help();
    if (auto p = browser_.draw()) {
      if (browser_save_ == kBrowseSaveParams) save_params(*p);
      else if (browser_save_ == kBrowseLoadParams) load_params(*p);
      else if (browser_save_ >= 0) save(browser_save_, *p, false);
      else open(*p);
    }
    if (!overwrite_path_.empty()) {  // Save onto an existing file asks first
      ImGui::OpenPopup("Overwrite?");
      if (ImGui::BeginPopupModal("Overwrite?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        ImGui::Text("%s already exists.", overwrite_path_.c_str());
        if (ImGui::Button("Overwrite")) {
          save(overwrite_version_, overwrite_path_, true);
          overwrite_path_.clear();
          ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (ImGui::Button("Cancel") || script_active()) {
          log("not saved: " + overwrite_path_ + " exists");
          overwrite_path_.clear();
          ImGui::CloseCurrentPopup();
        }
        ImGui::EndPopup();
      }
    }
    if (!error_popup_.empty()) {
      ImGui::OpenPopup("Error");
      if (ImGui::BeginPopupModal("Error", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        ImGui::PushTextWrapPos(520);
        ImGui::TextUnformatted(error_popup_.c_str());
        ImGui::PopTextWrapPos();
        if (ImGui::Button("OK") || script_active()) {
          error_popup_.clear();
          ImGui::CloseCurrentPopup();
        }
        ImGui::EndPopup();
      }
    }
  }

  void draw_file_section() {
    if (ImGui::Button("Open...")) {
      browser_save_ = -1;
      browser_.open(FileBrowser::Mode::kOpen, "Open mesh", loaded_ ? fs::path(loaded_->path).parent_path().string() : "");
    }
    ImGui::SameLine();
    if (ImGui::BeginCombo("##recent", "Recent files")) {
      for (const std::string& f : recent_.list())
        if (ImGui::Selectable(f.c_str())) open(f);
      ImGui::EndCombo();
    }
    ImGui::SameLine();
    if (ImGui::Button("Save...")) ImGui::OpenPopup("save_version");
    if (ImGui::BeginPopup("save_version")) {
      for (int v = 0; v < kVersionCount; ++v)
        if (versions_[v].mesh && ImGui::Selectable(kVersionNames[v])) {
          browser_save_ = v;
          browser_.open(FileBrowser::Mode::kSave, std::string("Save the ") + kVersionNames[v] + " mesh");
        }
      ImGui::EndPopup();
    }
    if (ImGui::Button("Help (F1)")) show_help_ = !show_help_;
    tooltip("Mouse and keyboard shortcuts");
    ImGui::SameLine();
    ImGui::TextDisabled("drop a mesh file on the window to open it");
  }

  void draw_job_section() {
    if (runner_.busy()) {
      ImGui::TextWrapped("%s", runner_.name().c_str());
      ImGui::ProgressBar(static_cast<float>(runner_.progress()), ImVec2(-80, 0));
      ImGui::SameLine();
      if (ImGui::Button("Cancel")) runner_.cancel();
    } else {
      ImGui::TextDisabled("idle - frame %.1f ms", frame_ms_);
    }
    ImGui::Separator();
  }

  void draw_info() {
    if (!loaded_) return ImGui::TextDisabled("no mesh");
    const MeshStats& s = loaded_->stats;
    ImGui::TextWrapped("%s", loaded_->path.c_str());
    ImGui::Text("V %d  F %d  E %d  genus %d  boundary loops %d", s.vertices, s.faces, s.edges, s.genus, s.boundary_loops);
    if (!loaded_->semiregular) {
      ImGui::TextColored(ImVec4(1, 0.5f, 0.3f, 1), "not semiregular");
      ImGui::TextWrapped("%s", s.reason.c_str());
      draw_remesh();
      return;
    }
    if (ImGui::BeginTable("levels", 5, ImGuiTableFlags_Borders | ImGuiTableFlags_SizingFixedFit)) {
      for (const char* h : {"level", "V", "F", "E", "mean edge"}) ImGui::TableSetupColumn(h);
      ImGui::TableHeadersRow();
      for (const LevelStats& l : s.per_level) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn(), ImGui::Text("%d", l.level);
        ImGui::TableNextColumn(), ImGui::Text("%d", l.vertices);
        ImGui::TableNextColumn(), ImGui::Text("%d", l.faces);
        ImGui::TableNextColumn(), ImGui::Text("%d", l.edges);
        ImGui::TableNextColumn(), ImGui::Text("%.4g", l.mean_edge_length);
      }
      ImGui::EndTable();
    }
    if (!fields_.errors().empty()) {  // the settings hold the last accepted values; say which field is refused
      ImGui::TextWrapped("capacity: computed with the last accepted values (%s)", fields_.errors().begin()->second.c_str());
    }
    const Capacities c = capacities(*loaded_->hierarchy, settings_.params.wm);
    const int J = settings_.params.wm.max_levels > 0 ? std::min(settings_.params.wm.max_levels, s.levels) : s.levels;
    ImGui::TextWrapped("J = %d (%s): the robust mark's level; extraction needs --max-levels %d", J,
                levels_auto_ ? "chosen for the robust payload" : settings_.params.wm.max_levels < 0 ? "all levels" : "as set", J);
    ImGui::TextWrapped("capacity: robust %d edges, fragile %d edges", c.robust_edges, c.fragile_edges);
    if (c.hc_bits >= 0) ImGui::TextWrapped("high-capacity: %lld bits (%lld bytes) at level %d", c.hc_bits, c.hc_bits / 8, c.hc_level);
    else ImGui::TextWrapped("high-capacity: %s", c.hc_problem.c_str());
  }

  // Offered when the loaded mesh is not semiregular (issue "remesher"): the result replaces the original.
  void draw_remesh() {
    ImGui::Separator();
    ImGui::TextUnformatted("Remesh into a semiregular mesh");
    input_int("base vertices", &remesh_.base_vertices, "Vertices of the base mesh after quadric simplification");
    input_int("levels J", &remesh_.levels, "1-to-4 refinements over the base; the robust mark lives at level J");
    input_int("passes", &remesh_.passes, "Coverage and untangling passes after the mapping from the base");
    input_int("untangling rounds", &remesh_.iterations, "At most this many untangling rounds per pass");
    ImGui::Checkbox("normalize first", &remesh_normalize_);
    ImGui::BeginDisabled(runner_.busy());
    if (ImGui::Button("Remesh")) remesh_job();
    ImGui::EndDisabled();
  }

  void remesh_job() {
    if (!loaded_) return;
    const Mesh input = loaded_->mesh;
    const RemeshOptions o = remesh_;
    const bool normalize = remesh_normalize_;
    const std::string path = loaded_->path;
    const WatermarkParams params = params_for_next_mesh();
    runner_.start("remesh", [this, input, o, normalize, path, params](Progress& p) -> JobRunner::Commit {
      auto report = std::make_shared<RemeshReport>();
      auto loaded = std::make_shared<LoadedMesh>(remesh_mesh(input, path + " (remeshed)", o, normalize, params, *report, p));
      return [this, loaded, report] {
        loaded_ = loaded;
        for (Version& v : versions_) v = Version{};
        informed_.reset();
        versions_[kOriginal].mesh = loaded->mesh;
        versions_[kOriginal].generation = ++generation_;
        left_version_ = right_version_ = kOriginal;
        map_ = "none";
        fit_pending_ = true;
        char b[256];
        std::snprintf(b, sizeof b, "remeshed: %d base vertices, J = %d, %d vertices; HD %.3g%%, RMS %.3g%% of the diagonal, %d flipped",
                      report->base_vertices, loaded->stats.levels, report->vertices, report->hd_relative * 100,
                      report->rms_relative * 100, report->flipped);
        log(b);
        choose_levels();
      };
    });
  }

  void draw_watermark() {
    WatermarkParams& w = settings_.params.wm;
    static char key[256] = "";
    if (!key_init_) {
      std::snprintf(key, sizeof key, "%s", settings_.key.c_str());
      key_init_ = true;
    }
    if (ImGui::Button("Save params...")) {
      browser_save_ = kBrowseSaveParams;
      browser_.open(FileBrowser::Mode::kSave, "Save the parameters (no key): hwm embed / extract --params FILE");
    }
    tooltip("Writes the parameters as hwm embed --save-params does (JSON, no key), for --params on the command line");
    ImGui::SameLine();
    if (ImGui::Button("Load params...")) {
      browser_save_ = kBrowseLoadParams;
      browser_.open(FileBrowser::Mode::kOpen, "Load parameters (--params FILE.json)");
    }
    ImGui::SameLine();
    if (ImGui::Button("Reset")) reset_params();
    tooltip("Every parameter back to its default (docs/parameters.md); max levels back to automatic");
    if (ImGui::Button("Copy CLI command")) copy_cli_commands();
    tooltip("Copies the hwm embed and hwm extract commands for the current settings, key included, to the clipboard");
    if (ImGui::InputText("key", key, sizeof key, show_key_ ? 0 : ImGuiInputTextFlags_Password)) settings_.key = key;
    tooltip("The secret passphrase: K_rob, K_hc, K_m1, K_theta, K_t_theta, K_m2, K_r and K_t_r derive from it (docs/keys.md)");
    ImGui::SameLine();
    ImGui::Checkbox("show##key", &show_key_);
    if (fields_.field("max_levels", settings_.params)) levels_auto_ = false;
    fields_.field("precision", settings_.params);
    ImGui::Separator();
    ImGui::Checkbox("robust", &settings_.robust);
    char hex[129];
    std::snprintf(hex, sizeof hex, "%s", settings_.robust_hex.c_str());
    if (ImGui::InputText("payload (hex)", hex, sizeof hex)) settings_.robust_hex = hex;
    tooltip("The R-bit robust payload w_1..w_R (Section IV-A), hex");
    fields_.field("epsilon_rob", settings_.params, 1);
    fields_.field("alpha_rob", settings_.params, 0.05);
    fields_.field("robust_max_edges", settings_.params);
    {
      bool paper = is_paper_mode(w.robust);
      if (ImGui::Checkbox("paper's scheme", &paper)) {
        if (paper) {
          w.robust = paper_robust_mode(w.robust);
        } else {  // the defaults beyond the paper, keeping the quantiser's parameters and the edge cap
          RobustOptions ours;
          ours.epsilon = w.robust.epsilon;
          ours.alpha = w.robust.alpha;
          ours.max_edges = w.robust.max_edges;
          w.robust = ours;
        }
      }
      tooltip("The paper's robust scheme (length sort, majority vote, the WCV norm), or ours: topology sync, soft decoding, convolutional code where it fits, smoothed primitive (docs/robust_sync.md)");
      int prim = static_cast<int>(w.robust.primitive);
      if (ImGui::Combo("primitive", &prim, "norm\0smoothed\0")) w.robust.primitive = static_cast<RobustOptions::Primitive>(prim);
      tooltip("What the robust mark quantises: the norm of each coarsest WCV (the paper), or the norm of the WCV between means of the dense vertices within some rings (robust to noise, quantisation and smoothing)");
      if (w.robust.primitive == RobustOptions::Primitive::kSmoothed)
        fields_.field("rings", settings_.params);
      fields_.field("unsmooth", settings_.params);
    }
    ImGui::Separator();
    ImGui::Checkbox("high-capacity", &settings_.high_capacity);
    char text[1024];
    std::snprintf(text, sizeof text, "%s", settings_.hc_text.c_str());
    if (ImGui::InputTextMultiline("text", text, sizeof text, ImVec2(-1, 40))) settings_.hc_text = text;
    tooltip("The high-capacity payload (Section V), framed with its length and a checksum");
    fields_.field("hc_level", settings_.params);
    fields_.field("G", settings_.params);
    fields_.field("epsilon_hc", settings_.params, 5);
    ImGui::Separator();
    ImGui::Checkbox("fragile", &settings_.fragile);
    fields_.field("M", settings_.params);
    {
      static const char* kStorages[] = {"default", "exact", "float32", "digits:7", "digits:6", "decimals:6"};
      const std::string current = storage_name(w.fragile.storage);
      int sel = 0;
      for (int i = 0; i < 6; ++i)
        if (current == kStorages[i]) sel = i;
      if (ImGui::Combo("storage", &sel, kStorages, 6)) w.fragile.storage = parse_storage(kStorages[sel], "storage");
      tooltip("The storage the fragile mark must survive untouched (docs/fragile.md): default covers float32, 7 "
              "significant digits and 6 decimals of a mesh in the unit sphere; exact tolerates nothing (the paper's steps)");
      ImGui::Checkbox("paper's fragile scheme", &w.fragile.paper);
      tooltip("The paper's theta / r quantisation with Delta_theta and Delta_r as given and nothing tolerated");
    }
    const bool paper_fragile = w.fragile.paper || (w.fragile.storage.kind == StorageSpec::Kind::kExact && w.fragile.tolerance <= 0);
    ImGui::BeginDisabled(!paper_fragile);
    fields_.field("delta_theta", settings_.params, 1);
    fields_.field("delta_r", settings_.params, 0.0005);
    fields_.field("alpha_theta", settings_.params, 0.01);
    fields_.field("alpha_r", settings_.params, 0.01);
    ImGui::EndDisabled();
    fields_.field("fragile_tolerance", settings_.params, 0.0001);
    ImGui::Separator();
    const bool ready = loaded_ && loaded_->semiregular && !runner_.busy();
    ImGui::BeginDisabled(!ready);
    if (ImGui::Button("Embed")) embed();
    ImGui::SameLine();
    if (ImGui::Button("Extract / verify")) check(left_version_);
    tooltip("Extracts the robust and high-capacity marks and verifies the fragile mark of the mesh shown on the left");
    ImGui::EndDisabled();
    input_text("reference", &reference_path_, "The owner's semiregular mesh (the watermarked or the original file) for the informed extraction; empty: the watermarked mesh in memory (docs/informed.md)");
    ImGui::BeginDisabled(runner_.busy() || !versions_[left_version_].mesh);
    if (ImGui::Button("Extract with reference")) check_informed_job(left_version_);
    tooltip("Aligns the mesh shown on the left (any connectivity: decimated, remeshed, cut) to the reference, resamples it and reads the robust mark; shows the reference with the distance and erased maps beside the aligned suspect");
    ImGui::EndDisabled();
    ImGui::Checkbox("MSDM / MSDM2", &perceptual_);
    tooltip("After embedding and after each attack, also measure the perceptual distortion: MSDM when the connectivity is shared (its local values are the \"msdm\" map) and MSDM2 (docs/metrics.md). HD and MRMS are always measured");
  }

  void draw_attack() {
    AttackOptions& a = attack_;
    int seed = static_cast<int>(a.seed);
    if (ImGui::InputInt("seed", &seed)) a.seed = static_cast<std::uint64_t>(std::max(seed, 0));
    ImGui::Checkbox("reorder", &a.reorder);
    ImGui::SameLine();
    ImGui::Checkbox("random similarity", &a.similarity);
    tooltip("A random rotation (uniform on SO(3)), translation up to one bounding-box diagonal and scale in [0.5, 2]");
    bool given = a.similarity_given.has_value();
    ImGui::SameLine();
    if (ImGui::Checkbox("given", &given)) {
      if (given) a.similarity_given = Similarity{};
      else a.similarity_given.reset();
    }
    tooltip("A given similarity: rotation axis and angle, translation, uniform scale");
    if (a.similarity_given) {
      Similarity& g = *a.similarity_given;
      double axis[3] = {g.axis.x, g.axis.y, g.axis.z}, tr[3] = {g.translation.x, g.translation.y, g.translation.z};
      if (ImGui::InputScalarN("axis", ImGuiDataType_Double, axis, 3)) g.axis = {axis[0], axis[1], axis[2]};
      input_double("angle (deg)", &g.angle_deg, "Rotation angle about the axis, degrees", 5);
      if (ImGui::InputScalarN("translate", ImGuiDataType_Double, tr, 3)) g.translation = {tr[0], tr[1], tr[2]};
      input_double("scale", &g.scale, "Uniform scale factor (> 0)", 0.1);
    }
    input_double("noise", &a.noise, "Uniform noise amplitude, fraction of the mean vertex-to-centre distance (0.0025 = 0.25%)", 0.0005);
    int kind = static_cast<int>(a.noise_kind);
    if (ImGui::Combo("noise kind", &kind, "uniform\0gaussian\0binary\0")) a.noise_kind = static_cast<NoiseKind>(kind);
    tooltip("uniform in [-A d, A d], Gaussian with sigma A d, or binary +-A d (Fig. 12(b)); also for local noise");
    input_int("smooth", &a.smooth, "Laplacian smoothing iterations (uniform weights, simultaneous update)");
    input_double("lambda", &a.lambda, "Laplacian smoothing factor lambda (the paper: 0.10)", 0.01);
    input_int("quantize", &a.quantize, "Quantisation bits (0: none)");
    int qm = a.quantize_mode == QuantizeMode::kBBox;
    if (ImGui::Combo("quantize mode", &qm, "center\0bbox\0")) a.quantize_mode = qm ? QuantizeMode::kBBox : QuantizeMode::kCenter;
    input_int("precision##attack", &a.precision, "Round every coordinate to N significant digits (0: none)");
    ImGui::Separator();
    input_double("local noise", &a.local_noise, "Noise inside the region only (Fig. 12(b))", 0.0005);
    input_double("local pull", &a.local_pull, "Pull the region along the centre's normal with a smooth falloff (Fig. 12(c))", 0.01);
    input_double("local rotate", &a.local_rotate, "Rotate the region rigidly, degrees (Fig. 12(d))", 1);
    // Narrower than the other fields, so that the Pick button beside it stays inside the panel (issue 22, bug 8).
    ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.45f);
    input_int("centre vertex", &a.region.center, "The region's centre; shift+click on the mesh or press Pick");
    ImGui::SameLine();
    if (ImGui::Button(picking_ ? "click..." : "Pick")) picking_ = !picking_;
    input_double("radius", &a.region.radius, "Region radius in mesh units", 0.01);
    ImGui::Separator();
    input_double("crop", &a.crop, "Remove this fraction of the bounding box along its longest axis", 0.05);
    input_double("simplify", &a.simplify, "Quadric simplification to this vertex ratio", 0.05);
    int sub = a.subdivide == "midpoint" ? 1 : (a.subdivide == "loop" ? 2 : 0);
    if (ImGui::Combo("subdivide", &sub, "none\0midpoint\0loop\0")) a.subdivide = sub == 1 ? "midpoint" : (sub == 2 ? "loop" : "");
    ImGui::BeginDisabled(runner_.busy() || !versions_[kOriginal].mesh || !a.any());
    if (ImGui::Button("Apply attack")) attack();
    ImGui::EndDisabled();
    tooltip("Attacks the watermarked mesh (or the original when nothing is embedded), then extracts and verifies");
  }

  void draw_view() {
    ImGui::Combo("left", &left_version_, kVersionNames, kVersionCount);
    ImGui::Checkbox("side by side", &side_by_side_);
    if (side_by_side_) ImGui::Combo("right", &right_version_, kVersionNames, kVersionCount);
    int mi = 0;
    for (int i = 0; i < kMapCount; ++i)
      if (map_ == kMapNames[i]) mi = i;
    if (ImGui::Combo("map", &mi, kMapNames, kMapCount)) map_ = kMapNames[mi];
    tooltip("Per-vertex displacement of each mark and of all three (Fig. 9), the fragile authentication map (Fig. 12), the distance of an attacked mesh, or the local MSDM (with MSDM / MSDM2 on)");
    int cm = static_cast<int>(colormap_);
    if (ImGui::Combo("colormap", &cm, "viridis\0plasma\0coolwarm\0")) colormap_ = static_cast<engine::Colormap>(cm);
    int rm = static_cast<int>(range_.mode);
    if (ImGui::Combo("range", &rm, "auto\0fixed\0symmetric\0")) {
      set_range_mode(static_cast<engine::ScalarRange::Mode>(rm));
    }
    if (range_.mode == engine::ScalarRange::Mode::kFixed) {
      if (ImGui::InputFloat("min", &range_.lo, 0, 0, "%.4g")) range_dirty_ = true;
      if (ImGui::InputFloat("max", &range_.hi, 0, 0, "%.4g")) range_dirty_ = true;
    }
    ImGui::Checkbox("flat", &flat_);
    ImGui::SameLine();
    ImGui::Checkbox("wireframe", &wireframe_);
    ImGui::SameLine();
    ImGui::Checkbox("colour bar", &colorbar_);
    if (ImGui::Button("Fit")) fit_pending_ = true;
    ImGui::SameLine();
    if (ImGui::Button("Save camera")) {
      try {
        write_file_atomically("camera.json", camera_.to_json().dump(2) + "\n");
        log("camera saved to camera.json");
      } catch (const std::exception& e) {
        log_error(e.what());
      }
    }
    ImGui::SameLine();
    if (ImGui::Button("Load camera")) {
      try {
        camera_.from_json(json::parse(read_file("camera.json")));
        log("camera restored from camera.json");
      } catch (const std::exception& e) {
        log_error(std::string("camera.json: ") + e.what());
      }
    }
    ImGui::InputInt2("shot size", shot_size_);
    ImGui::Checkbox("transparent", &transparent_);
    ImGui::SameLine();
    if (ImGui::Button("Screenshot")) {
      const std::string p = "hwm_screenshot_" + std::to_string(++shots_) + ".png";
      screenshot(p, std::clamp(shot_size_[0], 16, 8192), std::clamp(shot_size_[1], 16, 8192));
    }
  }

  void draw_check(const Version& v) {
    if (!v.check) return ImGui::TextDisabled("not extracted yet");
    const Extraction& x = v.check->extraction;
    if (x.robust) {
      const Bits expected = settings_.robust ? bits_from_hex(settings_.robust_hex) : Bits{};
      const std::string got = bits_to_hex(x.robust->bits), want = settings_.robust ? settings_.robust_hex : "";
      ImGui::Text("robust: ");
      for (size_t i = 0; i < got.size(); ++i) {
        ImGui::SameLine(0, 0);
        const bool ok = i < want.size() && std::tolower(want[i]) == got[i];
        ImGui::TextColored(ok ? ImVec4(0.5f, 1, 0.5f, 1) : ImVec4(1, 0.35f, 0.35f, 1), "%c", got[i]);
      }
      if (x.robust->correlation) ImGui::Text("  correlation %.3f, BER %.3f", *x.robust->correlation, *x.robust->ber);
      if (x.robust->checked)
        ImGui::Text(x.robust->smoothing_undone > 0 ? "  %s, after undoing %d smoothing iterations" : "  %s",
                    x.robust->intact ? "intact" : "not intact", x.robust->smoothing_undone);
    } else {
      ImGui::TextWrapped("robust: %s", x.robust_error.c_str());
    }
    if (x.high_capacity) {
      const auto& p = x.high_capacity->payload;
      if (p.intact) ImGui::TextWrapped("high-capacity: intact, \"%s\"", std::string(p.bytes.begin(), p.bytes.end()).c_str());
      else ImGui::TextWrapped("high-capacity: not intact (%s)", p.problem.c_str());
    } else {
      ImGui::TextWrapped("high-capacity: %s", x.hc_error.c_str());
    }
    if (x.fragile.partial)
      ImGui::TextWrapped("fragile: %d valid, %d invalid, %d structure lost vertices (not semiregular everywhere: the intact part was authenticated)", x.fragile.valid_vertices, x.fragile.invalid_vertices, x.fragile.structure_lost_vertices);
    else
      ImGui::Text("fragile: %d valid, %d invalid vertices", x.fragile.valid_vertices, x.fragile.invalid_vertices);
    if (!v.region.empty()) {
      const Localisation l = localisation(v.region, v.check->invalid);
      ImGui::Text("  region %d vertices: TPR %.3f, FPR %.4f", l.region, l.tpr, l.fpr);
    }
  }

  // "HD .., MRMS .. (x1e-3 of the diagonal: .. / ..), MSDM .., MSDM2 ..".
  static std::string distortion_text(const Distortion& d) {
    char buf[256];
    const MeshDistance& m = d.distance;
    std::snprintf(buf, sizeof buf, "HD %.3g, MRMS %.3g (x1e-3 of the diagonal: %.3g / %.3g)", m.hd, m.mrms,
                  1e3 * m.hd / m.bbox_diagonal, 1e3 * m.mrms / m.bbox_diagonal);
    std::string t = buf;
    if (d.msdm) std::snprintf(buf, sizeof buf, ", MSDM %.3f", *d.msdm), t += buf;
    if (d.perceptual) std::snprintf(buf, sizeof buf, ", MSDM2 %.3f", d.msdm2), t += buf;
    return t;
  }

  void draw_results() {
    if (report_) {
      ImGui::TextWrapped("embedding: %.1f ms, max displacement %.3g, mean %.3g", embed_ms_, report_->total_displacement.max,
                  report_->total_displacement.mean);
      if (embed_distortion_) ImGui::TextWrapped("against the original: %s", distortion_text(*embed_distortion_).c_str());
    }
    for (int v = 1; v < 3; ++v) {
      if (!versions_[v].mesh) continue;
      ImGui::Separator();
      ImGui::TextUnformatted(v == 1 ? "watermarked" : versions_[v].description.c_str());
      draw_check(versions_[v]);
      if (v == 2 && attack_distortion_) ImGui::TextWrapped("attack: %s", distortion_text(*attack_distortion_).c_str());
    }
    draw_informed();
  }

  void draw_messages() {
    ImGui::BeginChild("messages", ImVec2(0, 120), true);
    for (const auto& [m, err] : messages_) {
      if (err) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", m.c_str());
      else ImGui::TextWrapped("%s", m.c_str());
    }
    if (ImGui::GetScrollY() >= ImGui::GetScrollMaxY()) ImGui::SetScrollHereY(1.0f);
    ImGui::EndChild();
  }

  // ---------------------------------------------------------------- script mode
  bool script_active() const { return script_.is_array() && script_pos_ < script_.size(); }

  void run_script(int w, int h) {
    if (!script_.is_array()) return;
    if (script_pos_ >= script_.size()) return;
    if (wait_frames_ > 0) {
      --wait_frames_;
      return;
    }
    const json& a = script_[script_pos_];
    const std::string act = a.value("action", "");
    if (runner_.busy() && act != "cancel" && act != "frames" && act != "expect_busy") return;  // wait for the job
    ++script_pos_;
    try {
      if (act == "open") open(a.at("file").get<std::string>());
      else if (act == "embed") embed();
      else if (act == "extract") check(left_version_);
      else if (act == "extract_reference") {
        reference_path_ = a.value("reference", std::string());
        check_informed_job(a.contains("version") ? version_index(a["version"]) : left_version_);
      }
      else if (act == "attack") {
        attack_ = cli::attack_from_json(a.at("attack"), "script");
        attack();
      } else if (act == "params") {  // all or nothing: a refused value leaves the settings as they were
        ParameterSet next = settings_.params;
        cli::params_from_json(a.at("params"), next, "script");
        settings_.params = next;
        fields_.reset();
      } else if (act == "type") {  // a value typed into a parameter's field, as a user would
        const std::string text = a.at("value").is_string() ? a["value"].get<std::string>() : a["value"].dump();
        const std::string problem = fields_.type(a.at("field").get<std::string>(), text, settings_.params);
        if (!problem.empty()) {  // shown beside the field, as when typed; no popup
          messages_.push_back({problem, true});
          events_.push_back("field refused: " + problem);
        }
      } else if (act == "remesh") {
        remesh_.base_vertices = a.value("base_vertices", remesh_.base_vertices);
        remesh_.levels = a.value("levels", remesh_.levels);
        remesh_job();
      } else if (act == "view") {
        if (a.contains("left")) left_version_ = version_index(a["left"]);
        if (a.contains("right")) right_version_ = version_index(a["right"]), side_by_side_ = true;
        if (a.contains("side_by_side")) side_by_side_ = a["side_by_side"].get<bool>();
        if (a.contains("map")) map_ = a["map"].get<std::string>();
        if (a.contains("wireframe")) wireframe_ = a["wireframe"].get<bool>();
        if (a.contains("flat")) flat_ = a["flat"].get<bool>();
        if (a.contains("colormap")) colormap_ = engine::colormap_from_name(a["colormap"].get<std::string>());
        if (a.contains("yaw") || a.contains("pitch")) camera_.orbit(a.value("yaw", 0.0f), a.value("pitch", 0.0f));
        if (a.contains("range")) {
          const std::string m = a["range"].get<std::string>();
          set_range_mode(m == "fixed" ? engine::ScalarRange::Mode::kFixed
                         : m == "symmetric" ? engine::ScalarRange::Mode::kSymmetric : engine::ScalarRange::Mode::kAuto);
        }
      } else if (act == "frames") wait_frames_ = a.value("count", 1);
      else if (act == "cancel") runner_.cancel();
      else if (act == "msdm") perceptual_ = a.value("on", true);
      else if (act == "expect_busy") {
        if (!runner_.busy()) throw std::runtime_error("expected a running job");
      } else if (act == "screenshot") {
        // The window as the user sees it (UI included), read from the back buffer of this frame.
        std::vector<std::uint8_t> rows(4 * static_cast<size_t>(w) * h);
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        glReadBuffer(GL_BACK);
        glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
        engine::Image img(w, h);
        for (int y = 0; y < h; ++y) std::copy_n(&rows[4 * static_cast<size_t>(h - 1 - y) * w], 4 * static_cast<size_t>(w), img.at(0, y));
        for (size_t i = 3; i < img.rgba.size(); i += 4) img.rgba[i] = 255;
        engine::write_png(img, a.at("file").get<std::string>());
        log("screenshot " + a["file"].get<std::string>());
      } else if (act == "render") {
        screenshot(a.at("file").get<std::string>(), a.value("width", 800), a.value("height", 600));
      } else if (act == "save") {
        save(version_index(a.at("version")), a.at("file").get<std::string>(), a.value("overwrite", false));
      } else if (act == "save_params") save_params(a.at("file").get<std::string>());
      else if (act == "load_params") load_params(a.at("file").get<std::string>());
      else if (act == "reset_params") reset_params();
      else if (act == "copy_command") copy_cli_commands();
      else if (act == "key") shortcut(a.at("key").get<std::string>());
      else if (act == "quit") quit_ = true;
      else throw std::runtime_error("unknown script action \"" + act + "\"");
    } catch (const std::exception& e) {
      log_error("script action " + std::to_string(script_pos_ - 1) + ": " + e.what());
      script_failed_ = true;
    }
  }

  static double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  }

  static int version_index(const json& v) {
    const std::string s = v.get<std::string>();
    for (int i = 0; i < kVersionCount; ++i)
      if (s == kVersionNames[i]) return i;
    throw std::runtime_error("unknown version \"" + s + "\"");
  }

  void write_script_report() {
    if (options_.script_report.empty()) return;
    json r = {{"frames", frames_},
              {"frames_while_busy", frames_busy_},
              {"max_frame_ms_while_busy", max_busy_frame_ms_},
              {"idle_frame_ms_median", median(idle_ms_)},
              {"gl", engine::gl_description()},
              {"events", events_},
              {"failed", script_failed_},
              {"field_errors", fields_.errors()},
              {"copied_commands", copied_commands_},
              {"view", {{"map", map_}, {"wireframe", wireframe_}, {"help_open", show_help_}}},
              {"shown", {{"left_version", kVersionNames[left_version_]}, {"left_uploaded_vertices", slots_[0].uploaded_vertices}}},
              {"range", {{"mode", static_cast<int>(range_.mode)}, {"lo", range_.lo}, {"hi", range_.hi},
                         {"used", {range_used_[0], range_used_[1]}}}},
              {"attack_region", {{"center", attack_.region.center}, {"radius", attack_.region.radius}}},
              {"params", cli::params_to_json(settings_.params)}};
    for (int v = 0; v < kVersionCount; ++v)
      if (versions_[v].check) r["checks"][kVersionNames[v]] = versions_[v].check->json;
    if (informed_) r["informed"] = informed_->json;
    if (embed_distortion_) r["distortion"]["watermarked"] = distortion_json(*embed_distortion_);
    if (attack_distortion_) r["distortion"]["attacked"] = distortion_json(*attack_distortion_);
    if (loaded_) r["loaded"] = {{"path", loaded_->path}, {"semiregular", loaded_->semiregular}, {"levels", loaded_->stats.levels},
                                {"vertices", loaded_->mesh.num_vertices()}};
    write_file_atomically(options_.script_report, r.dump(2) + "\n");
  }

  ViewerOptions options_;
  engine::Window window_;
  JobRunner runner_;
  Settings settings_;
  ParamFields fields_;  // the parameter fields: drafts the library refused, with its messages
  AttackOptions attack_;
  RemeshOptions remesh_;
  bool remesh_normalize_ = true;
  std::shared_ptr<LoadedMesh> loaded_;
  Version versions_[kVersionCount];
  std::optional<InformedCheck> informed_;
  std::string reference_path_;
  Slot slots_[2];
  std::optional<EmbedReport> report_;
  std::optional<Distortion> embed_distortion_, attack_distortion_;
  bool perceptual_ = true;  // MSDM / MSDM2 after embedding and attacks
  double embed_ms_ = 0;
  engine::Camera camera_;
  int generation_ = 0;
  int left_version_ = kOriginal, right_version_ = kOriginal;
  bool side_by_side_ = false, flat_ = false, wireframe_ = false, colorbar_ = true, transparent_ = false;
  bool fit_pending_ = false, picking_ = false, key_init_ = false, quit_ = false, show_remesh_hint_ = false;
  bool range_dirty_ = false;
  bool levels_auto_ = false;  // max levels was chosen by choose_levels(), not by the user
  std::string map_ = "none";
  engine::Colormap colormap_ = engine::Colormap::kViridis;
  engine::ScalarRange range_;
  std::array<float, 2> range_used_{0, 1};
  int panel_width_ = 430;
  int viewport_[4] = {0, 0, 1, 1};
  int shot_size_[2] = {1920, 1080};
  int shots_ = 0;
  FileBrowser browser_;
  int browser_save_ = -1;  // -1 open a mesh, 0.. save that version, or one of these:
  static constexpr int kBrowseSaveParams = 100, kBrowseLoadParams = 101;
  bool show_key_ = false;
  bool show_help_ = false;
  json copied_commands_ = nullptr;  // what "Copy CLI command" put on the clipboard last (the script report)
  std::string last_watermarked_file_;  // the last file the watermarked mesh was saved to (for the CLI command)
  std::string overwrite_path_;  // a Save onto this existing file waits for the user's answer
  int overwrite_version_ = 0;
  RecentFiles recent_;
  std::vector<std::pair<std::string, bool>> messages_;
  std::vector<std::string> events_;
  std::string error_popup_;
  json script_;
  size_t script_pos_ = 0;
  int wait_frames_ = 0;
  bool script_failed_ = false;
  long long frames_ = 0, frames_busy_ = 0;
  double max_busy_frame_ms_ = 0, frame_ms_ = 16;
  std::vector<double> idle_ms_;
};

}  // namespace

int run_viewer(const ViewerOptions& options) {
  // Read and checked once, before any window opens, so that a script with a mistake is refused at once.
  Viewer v(options, options.script.empty() ? json() : read_viewer_script(options.script));
  return v.run();
}

}  // namespace hwm::app
