// Script mode (--script, docs/viewer.md): one action per frame once no job runs, and the report.
#include "viewer/viewer_impl.h"

#include "cli/commands.h"
#include "report/reports.h"

namespace hwm::app {

bool Viewer::script_active() const { return script_.is_array() && script_pos_ < script_.size(); }

namespace {
bool is_input_action(const std::string& act) {
  return act == "click" || act == "type_text" || act == "press" || act == "drag" || act == "wheel" || act == "expect_widget";
}
}  // namespace

bool Viewer::script_next_is_input() const {
  if (!script_active()) return false;
  const std::string next = script_[script_pos_].value("action", "");
  return is_input_action(next) || next == "expect";
}

void Viewer::run_script(int w, int h) {
  if (!script_.is_array()) return;
  if (script_pos_ >= script_.size()) return;
  if (wait_frames_ > 0) {
    --wait_frames_;
    return;
  }
  const json& a = script_[script_pos_];
  const std::string act = a.value("action", "");
  if (input_.pending()) return;  // the last input action's steps are still being fed, one a frame
  const bool waits = act != "cancel" && act != "frames" && act != "expect_busy" && act != "wait_phase" &&
                     !a.value("while_busy", false);
  if (runner_.busy() && waits) return;  // wait for the job
  ++script_pos_;
  try {
    if (is_input_action(act)) script_input(a);
    else if (act == "expect") script_expect(a);
    else if (!script_work_action(a, act) && !script_view_action(a, act) && !script_file_action(a, act, w, h))
      throw std::runtime_error("unknown script action \"" + act + "\"");
  } catch (const std::exception& e) {
    log_error("script action " + std::to_string(script_pos_ - 1) + ": " + e.what());
    script_failed_ = true;
  }
}

bool Viewer::script_work_action(const json& a, const std::string& act) {
  if (act == "open") {
    open(a.at("file").get<std::string>());
  } else if (act == "embed") {
    embed();
  } else if (act == "extract") {
    extract_job(left_version_);
  } else if (act == "extract_reference") {
    reference_path_ = a.value("reference", std::string());
    extract_informed_job(a.contains("version") ? version_index(a["version"]) : left_version_);
  } else if (act == "attack") {
    attack_ = cli::attack_from_json(a.at("attack"), "script");
    attack_fields_.reset();
    attack();
  } else if (act == "params") {  // all or nothing: a refused value leaves the settings as they were
    WatermarkParams next = settings_.params;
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
    if (a.contains("base_vertices") && a["base_vertices"].is_string()) remesh_auto_ = a["base_vertices"] == "auto";
    else remesh_.base_vertices = a.value("base_vertices", remesh_.base_vertices), remesh_auto_ = false;
    remesh_.levels = a.value("levels", remesh_.levels);
    remesh_.min_angle_deg = a.value("min_angle_deg", remesh_.min_angle_deg);
    remesh_search_.budget_s = a.value("budget_s", remesh_search_.budget_s);
    remesh_job();
  } else if (act == "frames") {
    wait_frames_ = a.value("count", 1);
  } else if (act == "cancel") {  // "when_phase": once the job is in that step
    if (a.contains("when_phase") && waiting_for_phase(a["when_phase"].get<std::string>())) return true;
    cancel_job();
  } else if (act == "msdm") {
    perceptual_ = a.value("on", true);
  } else if (act == "expect_busy") {
    if (!runner_.busy()) throw std::runtime_error("expected a running job");
  } else if (act == "payload") {  // as typed into the payload fields
    if (a.contains("robust")) settings_.robust_hex = a["robust"].get<std::string>();
    if (a.contains("text")) settings_.hc_text = a["text"].get<std::string>();
  } else if (act == "wait_phase") {  // until the running job is in this step (it ran past it: fails)
    if (!runner_.busy()) throw std::runtime_error("no job is running to reach " + a["phase"].dump());
    waiting_for_phase(a["phase"].get<std::string>());
  } else if (act == "reset_params") {
    reset_params();
  } else if (act == "undo") {
    undo_params();
  } else if (act == "redo") {
    redo_params();
  } else {
    return false;
  }
  return true;
}

bool Viewer::script_view_action(const json& a, const std::string& act) {
  if (act == "view") {
    if (a.contains("left")) left_version_ = version_index(a["left"]);
    if (a.contains("right")) right_version_ = version_index(a["right"]), side_by_side_ = true;
    if (a.contains("side_by_side")) side_by_side_ = a["side_by_side"].get<bool>();
    if (a.contains("map")) map_ = a["map"].get<std::string>();
    if (a.contains("wireframe")) wireframe_ = a["wireframe"].get<bool>();
    if (a.contains("flat")) flat_ = a["flat"].get<bool>();
    if (a.contains("light")) headlight_ = a["light"] == "headlight";
    if (a.contains("background"))
      for (int k = 0; k < 3; ++k) background_[k] = a["background"][k].get<float>();
    if (a.contains("colormap")) colormap_ = engine::colormap_from_name(a["colormap"].get<std::string>());
    if (a.contains("preset")) view_preset(a["preset"].get<std::string>());
    if (a.contains("yaw") || a.contains("pitch")) camera_.orbit(a.value("yaw", 0.0f), a.value("pitch", 0.0f));
    // The next frames are drawn as during a drag (with the proxies of a large mesh).
    if (a.contains("moving_frames")) moving_frames_ = a["moving_frames"].get<int>();
    if (a.contains("range")) {
      const std::string m = a["range"].get<std::string>();
      set_range_mode(m == "fixed" ? engine::ScalarRange::Mode::kFixed
                     : m == "symmetric" ? engine::ScalarRange::Mode::kSymmetric : engine::ScalarRange::Mode::kAuto);
    }
  } else if (act == "key") {
    shortcut(a.at("key").get<std::string>());
  } else if (act == "pick") {  // a click at window pixel (x, y), or a vertex id on a version
    const bool centre = a.value("centre", false);
    if (a.contains("vertex"))
      pick_vertex(a.contains("version") ? version_index(a["version"]) : left_version_, a["vertex"].get<int>(), centre);
    else if (!pick_at(a.at("x").get<float>(), a.at("y").get<float>(), centre))
      throw std::runtime_error("no mesh under pixel (" + a["x"].dump() + ", " + a["y"].dump() + ")");
  } else if (act == "panels") {
    open_all_panels_ = true;
    if (a.contains("only"))
      for (const auto& n : a["only"]) panels_only_.insert(n.get<std::string>());
  } else if (act == "scroll") {
    scroll_to_bottom_ = true;
  } else if (act == "ui_scale") {
    ui_scale_ = a.at("scale").get<float>();
    ui_scale_dirty_ = true;
  } else if (act == "quit") {
    quit_ = true;
  } else if (act == "history") {
    if (a.contains("show")) show_attack(a["show"].get<size_t>() - 1);
    if (a.contains("compare")) compare_attack(a["compare"].get<size_t>() - 1);
    if (a.contains("drop")) drop_attack(a["drop"].get<size_t>() - 1);
  } else {
    return false;
  }
  return true;
}

bool Viewer::script_file_action(const json& a, const std::string& act, int w, int h) {
  if (act == "screenshot") {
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
  } else if (act == "save_params") {
    save_params(a.at("file").get<std::string>());
  } else if (act == "load_params") {
    load_params(a.at("file").get<std::string>());
  } else if (act == "copy_command") {
    copy_cli_commands();
  } else if (act == "shot") {
    shot(a.at("file").get<std::string>(), a.value("scale", shot_scale_));
  } else {
    return false;
  }
  return true;
}

// Checks of the state, failing the script with what was found.
void Viewer::script_expect(const json& a) {
  if (a.contains("param")) {
    const ParamSpec* p = find_parameter(a["param"].get<std::string>());
    const double v = p->get(settings_.params);
    if (v != a.at("value").get<double>())
      throw std::runtime_error(p->key + " is " + field_text(v, false) + ", not " + a["value"].dump());
  }
  if (a.contains("map") && map_ != a["map"].get<std::string>()) throw std::runtime_error("the map is " + map_);
  if (a.contains("left") && left_version_ != version_index(a["left"]))
    throw std::runtime_error(std::string("the left part shows the ") + kVersionNames[left_version_] + " mesh");
  if (a.contains("history") && a["history"].get<size_t>() != history_.size())
    throw std::runtime_error("the history holds " + std::to_string(history_.size()) + " attacks");
  if (a.contains("error_shown") && a["error_shown"].get<bool>() == error_popup_.empty())
    throw std::runtime_error(error_popup_.empty() ? "no error is shown" : "an error is shown: " + error_popup_);
}

bool Viewer::waiting_for_phase(const std::string& phase) {
  if (!runner_.busy() || runner_.phase() == phase) {
    phase_waits_ = 0;
    return false;
  }
  if (++phase_waits_ > 20000) throw std::runtime_error("the job never reached \"" + phase + "\"");
  --script_pos_;  // this action again next frame
  return true;
}

void Viewer::script_input(const json& a) {
  const std::string act = a.at("action").get<std::string>();
  std::optional<ItemRecord> w;
  if (a.contains("widget")) {
    const std::string name = a["widget"].get<std::string>();
    w = item_record(name);
    if (act == "expect_widget") {
      if (a.contains("shown") && a["shown"].get<bool>() != w.has_value())
        throw std::runtime_error("widget \"" + name + "\" is " + (w ? "shown" : "not shown"));
      if (a.contains("enabled") && w && a["enabled"].get<bool>() != w->enabled)
        throw std::runtime_error("widget \"" + name + "\" is " + (w->enabled ? "enabled" : "disabled"));
      return;
    }
    if (w && !w->visible && act != "expect_widget") {  // scrolled out of the panel: scroll to it, then aim
      if (++scroll_tries_ > 5) throw std::runtime_error("widget \"" + name + "\" stays out of sight");
      scroll_to_item(name);
      --script_pos_;  // this action again in a few frames
      wait_frames_ = 2;
      return;
    }
    scroll_tries_ = 0;
    if (!w) {
      std::string shown;
      for (const std::string& n : recent_items()) shown += (shown.empty() ? "" : ", ") + n;
      throw std::runtime_error("no widget \"" + name + "\" on screen (shown: " + shown + ")");
    }
  }
  const float cx = w ? 0.5f * (w->rect[0] + w->rect[2]) : a.value("x", 0.0f);
  const float cy = w ? 0.5f * (w->rect[1] + w->rect[3]) : a.value("y", 0.0f);
  if (act == "click") {
    input_.click(cx, cy, a.value("button", 0), a.value("shift", false), a.value("double", false));
  } else if (act == "type_text") {
    // A field is clicked near its left end (its label is on the right), its text selected and replaced.
    if (w) {
      input_.click(w->rect[0] + 6, cy);
      input_.key(key_code("a"), true);
    }
    input_.type(a.at("text").get<std::string>());
    if (a.value("enter", true)) input_.key(key_code("enter"));
  } else if (act == "press") {
    input_.key(key_code(a.at("key").get<std::string>()), a.value("ctrl", false), a.value("shift", false));
  } else if (act == "drag") {
    const auto& f = a.at("from");
    const auto& t = a.at("to");
    input_.drag(f[0].get<float>(), f[1].get<float>(), t[0].get<float>(), t[1].get<float>(), a.value("button", 0),
                a.value("steps", 8));
  } else if (act == "wheel") {
    input_.wheel(cx, cy, a.value("turns", 1.0f));
  }
}

double Viewer::median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

int Viewer::version_index(const json& v) {
  const std::string s = v.get<std::string>();
  for (int i = 0; i < kVersionCount; ++i)
    if (s == kVersionNames[i]) return i;
  throw std::runtime_error("unknown version \"" + s + "\"");
}

void Viewer::write_script_report() {
  if (options_.script_report.empty()) return;
  json r = {{"frames", frames_},
            {"frames_while_busy", frames_busy_},
            {"max_frame_ms_while_busy", max_busy_frame_ms_},
            {"idle_frame_ms_median", median(idle_ms_)},
            {"scene_draws", scene_draws_},
            {"coarse_draws", coarse_draws_},
            {"gl", engine::gl_description()},
            {"events", events_},
            {"cancels", cancels_},
            {"failed", script_failed_},
            {"field_errors", fields_.errors()},
            {"attack_field_errors", attack_fields_.errors()},
            {"view_field_errors", view_fields_.errors()},
            {"copied_commands", copied_commands_},
            {"view", {{"map", map_}, {"wireframe", wireframe_}, {"help_open", show_help_}, {"camera", camera_.to_json()}}},
            {"shown", {{"left_version", kVersionNames[left_version_]}, {"left_uploaded_vertices", slots_[0].uploaded_vertices}}},
            {"range", {{"mode", static_cast<int>(range_.mode)}, {"lo", range_.lo}, {"hi", range_.hi},
                       {"used", {range_used_[0], range_used_[1]}}}},
            {"attack_region", {{"center", attack_.region.center}, {"radius", attack_.region.radius}}},
            {"params", cli::params_to_json(settings_.params)},
            {"picked", picked_json()},
            {"overflow_px", overflow_px_},
            {"job_line", {{"busy_frames", job_line_.busy_frames}, {"cancel_visible", job_line_.cancel_visible},
                          {"panel_scroll", job_line_.panel_scroll}}},
            {"ui_scale", ui_scale_},
            {"panel_width", panel_width_}};
  {
    int ww = 0, wh = 0;
    window_.window_size(ww, wh);
    r["window"] = {{"width", ww}, {"height", wh}};
  }
  for (const SlotLayout& l : layout_)
    r["layout"].push_back({{"area", l.area}, {"mesh", l.mesh}, {"colorbar", l.bar_shown ? json(l.bar) : json(nullptr)},
                           {"version", l.version >= 0 ? json(kVersionNames[l.version]) : json(nullptr)}, {"label", l.label}});
  for (int v = 0; v < kVersionCount; ++v)
    if (versions_[v].check) r["checks"][kVersionNames[v]] = versions_[v].check->json;
  r["history"] = json::array();
  for (size_t i = 0; i < history_.size(); ++i) {
    const AttackRecord& h = history_[i];
    json e = {{"id", h.id}, {"description", h.version.description}, {"shown", history_shown_ == static_cast<int>(i)},
              {"compared", history_compared_ == static_cast<int>(i)}};
    if (h.version.check) e["check"] = h.version.check->json;
    r["history"].push_back(e);
  }
  r["undo_steps"] = undo_.size();
  r["redo_steps"] = redo_.size();
  if (informed_) r["informed"] = informed_->json;
  if (remesh_report_) r["remesh"] = report::remesh_json(*remesh_report_, remesh_);
  if (embed_distortion_) r["distortion"]["watermarked"] = distortion_json(*embed_distortion_);
  if (attack_distortion_) r["distortion"]["attacked"] = distortion_json(*attack_distortion_);
  if (loaded_) r["loaded"] = {{"path", loaded_->path}, {"semiregular", loaded_->semiregular}, {"levels", loaded_->stats.levels},
                              {"vertices", loaded_->mesh.num_vertices()}};
  write_file_atomically(options_.script_report, r.dump(2) + "\n");
}

}  // namespace hwm::app
