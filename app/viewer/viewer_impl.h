// The viewer's shared state: one Viewer object (the meshes it holds, the settings, the view, the jobs),
// implemented one file per concern so that a change to one panel touches one file:
//   viewer.cpp          window, frame loop (key taps held a frame), main panel layout, popups
//   viewer_jobs.cpp     open / embed / attack / extract / informed / remesh jobs; saving; CLI commands
//   viewer_scene.cpp    viewports, colour bars, labels, the picked-vertex marker, screenshots, mouse, picking
//   viewer_keys.cpp     keyboard shortcuts and the help window
//   viewer_history.cpp  the attack history (show, compare, drop) and undo / redo of the parameters
//   panel_*.cpp         the Info, Watermark, Attack, View and Results / Messages panels
//   viewer_script.cpp   script mode (--script) and its report
// Internal to app/viewer (viewer.h is the public entry point).
#pragma once

#include <glad/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <nlohmann/json.hpp>

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cli/attack_params.h"
#include "core/error.h"
#include "core/stopwatch.h"
#include "engine/camera.h"
#include "engine/renderer.h"
#include "engine/window.h"
#include "io/atomic_file.h"
#include "io/mesh_io.h"
#include "remesh/remesher.h"
#include "render/scene.h"
#include "session/session.h"
#include "viewer/file_browser.h"
#include "viewer/job_runner.h"
#include "viewer/param_fields.h"
#include "viewer/script.h"
#include "viewer/synthetic_input.h"
#include "viewer/viewer.h"
#include "viewer/widgets.h"

namespace hwm::app {

namespace fs = std::filesystem;
using json = nlohmann::json;

enum VersionId { kOriginal = 0, kWatermarked = 1, kAttacked = 2, kReference = 3, kAligned = 4, kCompared = 5 };
// kReference and kAligned hold an informed extraction's reference (with its distance and erased maps) and the
// suspect moved onto it (docs/informed.md).

struct Version {
  std::optional<Mesh> mesh;
  std::map<std::string, std::vector<float>> fields;
  std::optional<MarksRead> check;
  std::vector<std::uint8_t> region;
  std::string description;
  int generation = 0;  // bumped when the mesh changes, so renderers re-upload
};

// A semiregular mesh of more than kProxyAbove faces is drawn, while the camera moves, at its finest level
// with at most kProxyFaces (under llvmpipe, 1280 x 800: 41 ms a frame instead of 580 at 2.1M faces).
inline constexpr size_t kProxyAbove = 400000, kProxyFaces = 65536;

struct Slot {  // one viewport's renderer and what it holds
  std::unique_ptr<engine::MeshRenderer> renderer;
  int version = -1, generation = -1;
  std::string map;
  int field_generation = -1;
  int uploaded_vertices = 0;  // of the mesh in the renderer's buffers (the script report's "shown")
};

// One applied attack of the history: the attacked mesh with its maps, readings and description, and its
// distortion.
struct AttackRecord {
  int id = 0;
  Version version;
  std::optional<Distortion> distortion;
};
// At most this many attacks are kept (the oldest goes first).
inline constexpr size_t kHistoryLimit = 12;

// Files dropped on the window (GLFW's callback), opened by the frame loop.
extern std::deque<std::string> g_dropped;

class Viewer {

 public:
  // `script`: the --script actions, read and checked by run_viewer before any window opens (null: none).
  Viewer(const ViewerOptions& o, json script);

  ~Viewer();

  int run();

 private:
  // ---------------------------------------------------------------- jobs
  void open(const std::string& path);

  // The parameters a newly loaded or remeshed mesh is analysed with: a depth chosen automatically for the
  // previous mesh does not limit the next one.
  WatermarkParams params_for_next_mesh() const;

  // With "max levels" on auto (-1), stops the analysis at the coarsest level that still has room for the
  // robust payload (the bundled bunny has 12 edges at J = 6 but 192 at level 4).
  void choose_levels();

  void embed();

  void attack();

  void extract_job(int version);

  // Informed extraction of the mesh shown on the left against the reference file, or against the watermarked
  // mesh when no file is named; the reference and the aligned suspect become the last two versions.
  void extract_informed_job(int version);

  void draw_informed();

  // `overwrite`: the user confirmed (or the script said so); otherwise an existing file is not replaced.
  // ---------------------------------------------------------------- parameters (shared with the CLI)
  void save_params(const std::string& path);

  void load_params(const std::string& path);

  void reset_params();

  // Shell-quoted for a POSIX shell.
  static std::string quoted(const std::string& s);

  // The options that differ from the defaults, from the parameter table, and the J in force.
  std::string cli_parameter_options() const;

  std::pair<std::string, std::string> cli_commands() const;

  void copy_cli_commands();

  // "fixed" starts from the range shown now (it started at 0..1, which turned most maps one colour).
  void set_range_mode(engine::ScalarRange::Mode mode);

  void save(int version, const std::string& path, bool overwrite);
  // The file dialogs: open a mesh; save a version under a default name beside the input.
  void browse_open();
  void browse_save(int version);
  // `base`'s folder and stem with `tag` ("bunny_watermarked.off"; the .gz of a mesh counts as that mesh's
  // extension, and a format the writers lack becomes .off), numbered past existing files.
  static fs::path unused_name_beside(const fs::path& base, const std::string& tag);

  void screenshot(const std::string& path, int w, int h);

  void handle_status(const JobRunner::Status& st);
  // Cancel (the button, a script): asks the job to stop and notes when, and in which step.
  void cancel_job();
  struct {
    bool requested = false;
    std::string phase;
    std::chrono::steady_clock::time_point at;
  } cancel_;
  json cancels_ = json::array();  // per cancelled job: its step and the milliseconds it took to stop
  void apply_ui_scale();
  void save_prefs();

  void log(const std::string& m);
  void log_error(const std::string& m);

  // ---------------------------------------------------------------- scene
  engine::RenderStyle style_for(const Slot& s) const;

  void sync_slot(Slot& s, int version);

  // Per part of the 3D area (one, or two side by side), in window pixels from the top left: the part, the
  // mesh's viewport within it, the colour bar's strip, the version shown and its label.
  struct SlotLayout {
    std::array<int, 4> area{}, mesh{}, bar{};
    bool bar_shown = false;
    int bar_text_scale = 2;
    int version = -1;
    std::string label;
  };
  void layout_slots(int w, int h);
  void draw_scene(int w, int h);
  // Window pixel of `p` in part `l`, when in front of the camera and inside the viewport.
  std::optional<std::array<float, 2>> project(const SlotLayout& l, const Vec3& p) const;
  void draw_overlays();
  engine::Image compose_shot(int scale);
  // The Screenshot button: what the 3D area shows, `scale` times its on-screen size, to `path`.
  void shot(const std::string& path, int scale);
  const SlotLayout* slot_at(float x, float y) const;
  bool pick_at(float x, float y, bool set_centre);
  // Throws Error on a version not held or a vertex out of range.
  void pick_vertex(int version, int vertex, bool set_centre);
  json picked_json();
  void draw_picked();
  // front, back, left, right, top, bottom; throws InvalidParameter otherwise.
  void view_preset(const std::string& name);

  // ---------------------------------------------------------------- keyboard (docs/viewer.md)
  struct Shortcut {
    const char* key;
    const char* what;
  };
  static constexpr Shortcut kShortcuts[] = {
      {"Ctrl+O", "open a mesh"},
      {"Ctrl+S", "save the mesh shown on the left"},
      {"Ctrl+Q", "quit"},
      {"Ctrl+Z", "undo the last parameter change (Ctrl+Y or Ctrl+Shift+Z: redo)"},
      {"F", "fit the camera to the mesh"},
      {"Home", "reset the camera (front view) and fit"},
      {"Space", "show the original or the watermarked mesh on the left"},
      {"0-9", "map: 0 none, 1 robust, 2 high_capacity, 3 fragile, 4 total, 5 authentication, 6 distance, 7 msdm, "
              "8 informed_distance, 9 erased"},
      {"W", "wireframe on / off"},
      {"F1", "this help"},
  };

  // None while a text field has the keyboard or a popup is open, so typing a value never triggers one.
  void handle_keys();

  void shortcut(const std::string& k);

  void draw_help();

  void handle_mouse();


  // ---------------------------------------------------------------- UI
  void draw_ui();

  void draw_file_section();

  void draw_job_section();

  // Embed and Extract / verify, always in sight, and why they are off.
  void draw_actions();
  // Why the robust payload as typed cannot be embedded (empty: it can).
  std::string robust_payload_problem() const;

  void draw_info();

  // Offered when the loaded mesh is not semiregular (issue "remesher"): the result replaces the original;
  // after a remesh, its quality report (levels, targets met or missed, sizes tried) and the form again, to
  // remesh the same input with other settings.
  void draw_remesh();
  void draw_remesh_report();

  void remesh_job();

  void draw_watermark();
  // The Watermark panel's sections (panel_watermark.cpp).
  void draw_params_toolbar();
  void draw_key_and_levels();
  void draw_robust_settings();
  void draw_high_capacity_settings();
  void draw_fragile_settings();
  void draw_informed_and_metrics();

  void draw_attack();
  // The Attack panel's sections (panel_attack.cpp).
  void draw_global_attacks();
  void draw_local_attacks();
  void draw_connectivity_attacks();
  void draw_apply_attack();

  // ---------------------------------------------------------------- history (viewer_history.cpp)
  // The attack history: each applied attack is kept; one is shown as "attacked", another may be compared
  // beside it ("compared attack"), any may be dropped.
  void record_attack();
  // A new mesh or embedding: no attack of the old one is kept or compared.
  void clear_attack_history();
  // A new mesh: its parameter changes start afresh.
  void clear_undo();
  void show_attack(size_t i);
  void compare_attack(size_t i);
  void drop_attack(size_t i);
  void draw_history();
  // Undo / redo of the parameters (the key aside): a confirmed change, a Load, a Reset each make one step.
  void track_param_changes();
  void undo_params();
  void redo_params();
  static json settings_key(const Settings& s);

  void draw_view();
  // The View panel's sections (panel_view.cpp).
  void draw_versions_and_maps();
  void draw_shading();
  void draw_camera_controls();
  void draw_screenshot_controls();

  void draw_check(const Version& v);

  // "HD .., MRMS .. (x1e-3 of the diagonal: .. / ..), MSDM .., MSDM2 ..".
  static std::string distortion_text(const Distortion& d);

  void draw_results();

  void draw_messages();

  // ---------------------------------------------------------------- script mode
  bool script_active() const;
  // Whether the script's next action feeds input (click, type_text, press, drag, wheel) or checks the state
  // (expect, expect_widget): an error message then stays up until the script presses OK.
  bool script_next_is_input() const;

  void run_script(int w, int h);
  // One script action of each group (viewer_script.cpp); false for an action of another group.
  bool script_work_action(const json& a, const std::string& act);
  bool script_view_action(const json& a, const std::string& act);
  bool script_file_action(const json& a, const std::string& act, int w, int h);
  void script_expect(const json& a);

  static double median(std::vector<double> v);

  static int version_index(const json& v);

  void write_script_report();

  ViewerOptions options_;
  engine::Window window_;
  JobRunner runner_;
  Settings settings_;
  ParamFields fields_;  // the parameter fields: drafts the library refused, with its messages
  AttackOptions attack_;
  CommitFields attack_fields_;  // the Attack panel's numeric fields (refused values kept there, not in attack_)
  RemeshOptions remesh_;
  bool remesh_normalize_ = true, remesh_auto_ = false;
  AutoBase remesh_search_;
  std::shared_ptr<const RemeshReport> remesh_report_;  // the last remesh's, while its result is loaded
  std::shared_ptr<const LoadedMesh> remesh_input_;      // what it remeshed (before normalising)
  std::shared_ptr<LoadedMesh> loaded_;
  Version versions_[kVersionCount];
  std::vector<AttackRecord> history_;
  int history_shown_ = -1, history_compared_ = -1, attack_ids_ = 0;
  std::vector<Settings> undo_, redo_;
  Settings settings_seen_;  // the settings as of the last frame (what an undo step goes back to)
  json settings_seen_key_;
  std::optional<InformedMarksRead> informed_;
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
  bool headlight_ = true;
  std::array<float, 3> background_{0.16f, 0.17f, 0.20f}, base_color_{0.80f, 0.80f, 0.82f};
  CommitFields view_fields_;  // the fixed range's min and max
  engine::ScalarRange range_;
  std::array<float, 2> range_used_{0, 1};
  int panel_width_ = 430;
  int viewport_[4] = {0, 0, 1, 1};
  int shot_scale_ = 2;
  int shots_ = 0;
  std::vector<SlotLayout> layout_;  // of the last frame drawn
  struct Picked {
    int version = -1, vertex = -1;
  } picked_;
  std::vector<VertexPlace> places_;       // vertex_places of the loaded mesh, computed at the first pick
  int places_generation_ = -1;
  // The loaded mesh's coarse proxy (coarse_proxy), drawn while the camera moves, and the hierarchy it is of
  // (a weak reference: a generation can repeat after an extraction bumps one, a control block cannot).
  std::vector<unsigned> proxy_;
  std::weak_ptr<const Hierarchy> proxy_of_;
  int moving_frames_ = 0;  // frames still drawn with the proxies (set by a drag, a wheel turn or a script)
  bool same_connectivity(const Mesh& m) const;
  // Gives `v` the "texture" map (the loaded file's base colour per vertex) when it has the loaded connectivity.
  void add_texture(Version& v) const;
  json picked_readout_ = nullptr;  // picked_json(), cached under picked_key_
  std::string picked_key_;
  float overflow_px_ = 0;
  bool open_all_panels_ = false;
  bool scroll_to_bottom_ = false;  // the script's "scroll" action
  struct {
    long long busy_frames = 0, cancel_visible = 0;
    float panel_scroll = 0;
  } job_line_;
  std::set<std::string> panels_only_;  // the "panels" action's `only`: open these, close the others  // how far the panel's widest item of this frame reaches past its edge
  float ui_scale_ = 1;
  bool ui_scale_dirty_ = true;
  ImGuiStyle base_style_;
  std::string shot_dir_;  // where the last screenshot went (the file browser starts there)  // of the original version they were computed for
  FileBrowser browser_;
  int browser_save_ = -1;  // -1 open a mesh, 0.. save that version, or one of these:
  static constexpr int kBrowseSaveParams = 100, kBrowseLoadParams = 101, kBrowseScreenshot = 102;
  bool show_key_ = false;
  bool show_help_ = false;
  std::chrono::steady_clock::time_point copied_at_{};  // "copied" shows beside the button for a few seconds
  json copied_commands_ = nullptr;  // what "Copy CLI command" put on the clipboard last (the script report)
  std::string last_watermarked_file_;  // the last file the watermarked mesh was saved to (for the CLI command)
  std::string overwrite_path_;  // a Save onto this existing file waits for the user's answer
  int overwrite_version_ = 0;
  RecentFiles recent_;
  std::vector<std::pair<std::string, bool>> messages_;
  std::vector<std::string> events_;
  std::string error_popup_;
  json script_;
  SyntheticInput input_;  // the script's mouse and keyboard (click, type_text, press, drag, wheel)
  // The script's input actions: the widget's centre (or the pixel) clicked, the field typed into.
  void script_input(const json& a);
  size_t script_pos_ = 0;
  int scroll_tries_ = 0;  // frames an input action waited for its widget to scroll into sight
  int phase_waits_ = 0;   // frames a "wait_phase", or a "cancel" with "when_phase", has waited
  // True while the running job has not reached `phase` yet (the action is then tried again next frame);
  // throws after 20000 frames. False once it is there, or when no job runs.
  bool waiting_for_phase(const std::string& phase);
  int wait_frames_ = 0;
  bool script_failed_ = false;
  long long frames_ = 0, frames_busy_ = 0;
  long long scene_draws_ = 0;  // frames that drew a mesh (the others showed the cached picture)
  long long coarse_draws_ = 0;  // of which with the proxy
  double max_busy_frame_ms_ = 0, frame_ms_ = 16;
  std::vector<double> idle_ms_;
};

}  // namespace hwm::app
