// The viewer's window, frame loop and main panel layout (file and job lines, the collapsing panels, the
// modal popups); the panels, jobs, scene and script mode live in the files named in viewer_impl.h.
#include "viewer/viewer_impl.h"
#include "viewer/prefs.h"

#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui_internal.h>

#include <chrono>
#include <cstdlib>
#include <set>
#include <vector>

namespace hwm::app {

std::deque<std::string> g_dropped;

std::string default_mesh_path() {
  // HWM_ASSETS_DIR when set, else the source tree's assets (the executable lives in build*/app/) or an
  // installed copy's (PREFIX/share/hwm/assets).
  if (const char* d = std::getenv("HWM_ASSETS_DIR")) return std::string(d) + "/bunny_semiregular.off";
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  for (fs::path p = exe.parent_path(); !p.empty() && p != p.root_path(); p = p.parent_path()) {
    if (fs::exists(p / "assets/bunny_semiregular.off")) return (p / "assets/bunny_semiregular.off").string();
    // An installed hwm (cmake --install): PREFIX/bin/hwm and PREFIX/share/hwm/assets.
    if (fs::exists(p / "share/hwm/assets/bunny_semiregular.off")) return (p / "share/hwm/assets/bunny_semiregular.off").string();
  }
  return "assets/bunny_semiregular.off";
}

namespace {
void on_drop(GLFWwindow*, int count, const char** paths) {
  for (int i = 0; i < count; ++i) g_dropped.push_back(paths[i]);
}

// ImGui 1.86 reads keys as held or not once a frame, so a key pressed and released between two frames (a
// quick tap while a frame is slow, or while the viewer waits for events) was never seen: Ctrl+Q, F or a
// digit did nothing. In a frame where a key went down, every release is held back to the next frame, and so
// is every key event after it: the frame sees the keys as they were all down together (a Ctrl let go
// before its Q, as xdotool and fast fingers do, still makes Ctrl+Q).
GLFWkeyfun g_imgui_key = nullptr;
struct HeldKey {
  int key, scancode, action, mods;
};
std::vector<HeldKey> g_held_keys;
std::set<int> g_pressed_this_frame;

void on_key(GLFWwindow* w, int key, int scancode, int action, int mods) {
  if (!g_held_keys.empty() || (action == GLFW_RELEASE && !g_pressed_this_frame.empty())) {
    g_held_keys.push_back({key, scancode, action, mods});
    return;
  }
  if (action == GLFW_PRESS) g_pressed_this_frame.insert(key);
  if (g_imgui_key) g_imgui_key(w, key, scancode, action, mods);
}

// Before the frame's events: the key events held back in the last frame, in their order (held again where
// one would meet its own press).
void release_held_keys(GLFWwindow* w) {
  std::vector<HeldKey> held;
  held.swap(g_held_keys);
  g_pressed_this_frame.clear();
  for (const HeldKey& k : held) on_key(w, k.key, k.scancode, k.action, k.mods);
}
}  // namespace

Viewer::Viewer(const ViewerOptions& o, json script)
    : options_(o), window_(o.width, o.height, "hwm"), script_(std::move(script)) {
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsDark();
  // Opaque dialogs, drop-downs and windows: the mesh behind them showed through their text.
  for (ImGuiCol c : {ImGuiCol_PopupBg, ImGuiCol_WindowBg, ImGuiCol_ChildBg})
    ImGui::GetStyle().Colors[c].w = c == ImGuiCol_ChildBg ? 0.0f : 1.0f;
  ImGui::GetStyle().Colors[ImGuiCol_ModalWindowDimBg] = ImVec4(0.05f, 0.05f, 0.07f, 0.6f);
  ImGui_ImplGlfw_InitForOpenGL(window_.handle(), true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  glfwSetDropCallback(window_.handle(), on_drop);
  g_imgui_key = glfwSetKeyCallback(window_.handle(), on_key);  // ImGui's, called from on_key
  base_style_ = ImGui::GetStyle();
  ui_scale_ = o.ui_scale;
  for (Slot& s : slots_) s.renderer = std::make_unique<engine::MeshRenderer>();
  open(o.file.empty() ? default_mesh_path() : o.file);
}

Viewer::~Viewer() {
  runner_.cancel();
  runner_.wait();
  for (Slot& s : slots_) s.renderer.reset();
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
}

int Viewer::run() {
  while (!window_.should_close() && !quit_) {
    const auto t0 = std::chrono::steady_clock::now();
    release_held_keys(window_.handle());
    if (runner_.busy() || script_active() || !g_held_keys.empty()) glfwPollEvents();
    else glfwWaitEventsTimeout(0.05);
    while (!g_dropped.empty()) {
      open(g_dropped.front());
      g_dropped.pop_front();
    }
    handle_status(runner_.poll());
    if (ui_scale_dirty_) apply_ui_scale();
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    input_.apply(ImGui::GetIO());  // a script's clicks and typing, where the backend put the window system's
    ImGui::NewFrame();
    // A panel that throws (a bug: every value it shows is checked first) costs that frame's panels, not the
    // session: the message is shown, ImGui's open windows are closed, and the viewer goes on.
    try {
      draw_ui();
    } catch (const std::exception& e) {
      ImGui::ErrorCheckEndFrameRecover(nullptr);
      const std::string m = std::string("internal error while drawing the panels: ") + e.what();
      if (messages_.empty() || messages_.back().first != m) log_error(m);  // once, not every frame
    }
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
  save_prefs();
  return script_failed_ ? 1 : 0;
}

// Text and widgets `ui_scale_` times their size (fonts through the global scale, so nothing is re-rasterised),
// and the panel as wide in proportion.
void Viewer::apply_ui_scale() {
  ui_scale_ = std::clamp(ui_scale_, 0.75f, 2.5f);
  ImGuiStyle& style = ImGui::GetStyle();
  style = base_style_;
  style.ScaleAllSizes(ui_scale_);
  ImGui::GetIO().FontGlobalScale = ui_scale_;
  panel_width_ = static_cast<int>(430 * ui_scale_);
  ui_scale_dirty_ = false;
}

// The window size and UI scale of the last session, in $XDG_CONFIG_HOME/hwm/viewer.json (or
// ~/.config/hwm/viewer.json), used when --size and --ui-scale are not given.
void Viewer::save_prefs() {
  const std::string path = viewer_prefs_path();
  if (path.empty()) return;
  int w = 0, h = 0;
  window_.window_size(w, h);
  try {
    ViewerPrefs p{w, h, ui_scale_};
    write_viewer_prefs(path, p);
  } catch (const std::exception&) {
    // an unwritable config folder costs the remembered size only
  }
}

void Viewer::handle_status(const JobRunner::Status& st) {
  using K = JobRunner::Status::Kind;
  if (st.kind == K::kFailed) log_error(st.job + ": " + st.message);
  if (st.kind == K::kCancelled) log(st.message + "; the displayed meshes are unchanged");
  if (st.kind != K::kNone && cancel_.requested) {  // how long the job took to stop (the script report's "cancels")
    cancels_.push_back({{"job", st.job}, {"phase", cancel_.phase}, {"ms", ms_since(cancel_.at)},
                        {"cancelled", st.kind == K::kCancelled}});
    cancel_.requested = false;
  }
}

void Viewer::cancel_job() {
  if (!runner_.busy()) return;
  if (!cancel_.requested) cancel_ = {true, runner_.phase(), std::chrono::steady_clock::now()};
  runner_.cancel();
}

void Viewer::log(const std::string& m) {
  messages_.push_back({m, false});
  events_.push_back(m);
}

void Viewer::log_error(const std::string& m) {
  messages_.push_back({m, true});
  events_.push_back("error: " + m);
  error_popup_ = m;
}

void Viewer::draw_ui() {
  handle_mouse();
  handle_keys();
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(static_cast<float>(panel_width_), ImGui::GetIO().DisplaySize.y));
  ImGui::Begin("hwm", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                   ImGuiWindowFlags_NoScrollbar);
  draw_file_section();
  draw_actions();
  draw_job_section();  // above the scrolling part: a running job and Cancel stay in sight
  overflow_px_ = 0;  // measured afresh each frame
  ImGui::BeginChild("panels");
  // A script's "panels" action opens every panel (so that a test sees all of them), or only those it names.
  auto header = [&](const char* name, bool open_by_default) {
    if (open_all_panels_) ImGui::SetNextItemOpen(panels_only_.empty() || panels_only_.count(name) > 0);
    return ImGui::CollapsingHeader(name, open_by_default ? ImGuiTreeNodeFlags_DefaultOpen : 0);
  };
  if (header("Info", true)) draw_info();
  if (header("Watermark", true)) draw_watermark();
  if (header("Attack", false)) draw_attack();
  if (header("View", true)) draw_view();
  if (header("Results", true)) draw_results();
  if (header("Messages", true)) draw_messages();
  open_all_panels_ = false;
  panels_only_.clear();
  if (scroll_to_bottom_) {
    ImGui::SetScrollY(ImGui::GetScrollMaxY());
    scroll_to_bottom_ = false;
  }
  job_line_.panel_scroll = ImGui::GetScrollY();
  overflow_px_ = std::max(overflow_px_, overflow_px());
  ImGui::EndChild();
  overflow_px_ = std::max(overflow_px_, overflow_px());
  ImGui::End();
  draw_overlays();
  track_param_changes();
  if (show_help_) draw_help();
  if (auto p = browser_.draw()) {
    if (browser_save_ == kBrowseSaveParams) save_params(*p);
    else if (browser_save_ == kBrowseLoadParams) load_params(*p);
    else if (browser_save_ == kBrowseScreenshot) {
      shot_dir_ = fs::path(*p).parent_path().string();
      shot(*p, shot_scale_);
    } else if (browser_save_ >= 0 && browser_save_ < kVersionCount) save(browser_save_, *p, false);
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
      // A script closes it by itself unless its next action is input (which then has to press OK, as a user).
      if (button("OK") || (script_active() && !script_next_is_input())) {
        error_popup_.clear();
        ImGui::CloseCurrentPopup();
      }
      ImGui::EndPopup();
    }
  }
}

void Viewer::draw_file_section() {
  if (button("Open...")) browse_open();
  ImGui::SameLine();
  if (ImGui::BeginCombo("##recent", "Recent files")) {
    for (const std::string& f : recent_.list())
      if (ImGui::Selectable(f.c_str())) open(f);
    ImGui::EndCombo();
  }
  ImGui::SameLine();
  if (button("Save...")) ImGui::OpenPopup("save_version");
  if (ImGui::BeginPopup("save_version")) {
    for (int v = 0; v < kVersionCount; ++v)
      if (versions_[v].mesh) {
        if (ImGui::Selectable(kVersionNames[v])) browse_save(v);
        remember_item(std::string("save ") + kVersionNames[v]);
      }
    ImGui::EndPopup();
  }
  if (ImGui::Button("Help (F1)")) show_help_ = !show_help_;
  tooltip("Mouse and keyboard shortcuts");
  ImGui::SameLine();
  ImGui::TextDisabled("drop a mesh file on the window to open it");
}

void Viewer::browse_open() {
  browser_save_ = -1;
  browser_.open(FileBrowser::Mode::kOpen, "Open mesh", loaded_ ? fs::path(loaded_->path).parent_path().string() : "", "",
                "OBJ, OFF, PLY, STL, glTF (.gltf, .glb), or the .gz of the first three");
}

fs::path Viewer::unused_name_beside(const fs::path& base, const std::string& tag) {
  std::string stem = base.stem().string(), ext = base.extension().string();
  if (ext == ".gz") stem = fs::path(stem).stem().string(), ext = fs::path(base.stem()).extension().string();
  // The input's own format, so that a marked copy keeps its UVs, normals and materials (save_version).
  if (ext != ".obj" && ext != ".off" && ext != ".ply" && ext != ".glb" && ext != ".gltf") ext = ".off";
  fs::path name = base.parent_path() / (stem + "_" + tag + ext);
  std::error_code ec;
  for (int n = 2; fs::exists(name, ec) && n < 1000; ++n)
    name = base.parent_path() / (stem + "_" + tag + "_" + std::to_string(n) + ext);
  return name;
}

// The name offered: the input's stem and the version ("bunny_watermarked.off"), numbered past existing files.
void Viewer::browse_save(int version) {
  browser_save_ = version;
  std::string tag = kVersionNames[version];
  std::replace(tag.begin(), tag.end(), ' ', '_');
  const fs::path name = unused_name_beside(loaded_ ? fs::path(loaded_->path) : fs::path("mesh.off"), tag);
  browser_.open(FileBrowser::Mode::kSave, std::string("Save the ") + kVersionNames[version] + " mesh",
                name.parent_path().string(), name.filename().string(),
                "The extension chooses the format: .obj, .off or .ply (written atomically, never over the input)");
}

void Viewer::draw_job_section() {
  // One line of the same height busy or idle, so the panels below never move when a job starts or ends.
  if (runner_.busy()) {
    char overlay[160];
    const std::string phase = runner_.phase();
    std::snprintf(overlay, sizeof overlay, "%.60s%s%s %d%%", runner_.name().c_str(), phase.empty() ? "" : ": ", phase.c_str(),
                  static_cast<int>(100 * runner_.progress()));
    ImGui::ProgressBar(static_cast<float>(runner_.progress()), ImVec2(-80 * ui_scale_, 0), overlay);
    ImGui::SameLine();
    if (button("Cancel##job")) cancel_job();
    // Counted for the script report: a running job's Cancel must stay in sight however the panels scroll.
    ++job_line_.busy_frames;
    if (ImGui::IsItemVisible()) ++job_line_.cancel_visible;
  } else {
    ImGui::AlignTextToFramePadding();
    ImGui::TextDisabled("idle - frame %.1f ms", frame_ms_);
  }
  ImGui::Separator();
}

int run_viewer(const ViewerOptions& given) {
  // Read and checked once, before any window opens, so that a script with a mistake is refused at once.
  json script = given.script.empty() ? json() : read_viewer_script(given.script);
  ViewerOptions options = given;
  const std::string prefs_path = viewer_prefs_path();
  const std::optional<ViewerPrefs> prefs = prefs_path.empty() ? std::nullopt : read_viewer_prefs(prefs_path);
  const ViewerPrefs use = prefs.value_or(ViewerPrefs{});
  if (options.width <= 0 || options.height <= 0) options.width = use.width, options.height = use.height;
  if (!(options.ui_scale > 0)) options.ui_scale = use.ui_scale;
  Viewer v(options, std::move(script));
  return v.run();
}

}  // namespace hwm::app
