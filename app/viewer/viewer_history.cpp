// The attack history (each applied attack kept as a version to show again, compare beside another, or drop)
// and undo / redo of the parameters.
#include "viewer/viewer_impl.h"

namespace hwm::app {

void Viewer::record_attack() {
  AttackRecord r;
  r.id = ++attack_ids_;
  r.version = versions_[kAttacked];
  r.distortion = attack_distortion_;
  history_.push_back(std::move(r));
  if (history_.size() > kHistoryLimit) {
    history_.erase(history_.begin());
    if (history_compared_ >= 0) --history_compared_;
  }
  history_shown_ = static_cast<int>(history_.size()) - 1;
}

void Viewer::clear_attack_history() {
  history_.clear();
  history_shown_ = history_compared_ = -1;
  versions_[kCompared] = Version{};
  if (right_version_ == kCompared) side_by_side_ = false;
}

void Viewer::clear_undo() {
  undo_.clear(), redo_.clear();
  settings_seen_key_ = nullptr;
}

void Viewer::show_attack(size_t i) {
  if (i >= history_.size()) throw Error("no attack " + std::to_string(i + 1) + " in the history");
  versions_[kAttacked] = history_[i].version;
  versions_[kAttacked].generation = ++generation_;
  attack_distortion_ = history_[i].distortion;
  history_shown_ = static_cast<int>(i);
  left_version_ = kAttacked;
  log("showing attack " + std::to_string(history_[i].id) + ": " + history_[i].version.description);
}

void Viewer::compare_attack(size_t i) {
  if (i >= history_.size()) throw Error("no attack " + std::to_string(i + 1) + " in the history");
  versions_[kCompared] = history_[i].version;
  versions_[kCompared].description = "attack " + std::to_string(history_[i].id) + ": " + history_[i].version.description;
  versions_[kCompared].generation = ++generation_;
  history_compared_ = static_cast<int>(i);
  if (versions_[kAttacked].mesh) left_version_ = kAttacked;
  right_version_ = kCompared;
  side_by_side_ = true;
}

void Viewer::drop_attack(size_t i) {
  if (i >= history_.size()) throw Error("no attack " + std::to_string(i + 1) + " in the history");
  const int at = static_cast<int>(i);
  if (history_shown_ == at) {  // the shown attack goes with it: the watermarked mesh is shown instead
    versions_[kAttacked] = Version{};
    attack_distortion_.reset();
    history_shown_ = -1;
    if (left_version_ == kAttacked) left_version_ = versions_[kWatermarked].mesh ? kWatermarked : kOriginal;
  } else if (history_shown_ > at) {
    --history_shown_;
  }
  if (history_compared_ == at) {
    versions_[kCompared] = Version{};
    history_compared_ = -1;
    if (right_version_ == kCompared) side_by_side_ = false;
  } else if (history_compared_ > at) {
    --history_compared_;
  }
  log("dropped attack " + std::to_string(history_[i].id) + " from the history");
  history_.erase(history_.begin() + at);
}

void Viewer::draw_history() {
  if (history_.empty()) return ImGui::TextDisabled("history: no attack applied yet");
  wrapped("history: show one as \"attacked\", compare one beside it, drop one");
  if (!ImGui::BeginTable("history", 3, ImGuiTableFlags_SizingStretchProp | ImGuiTableFlags_RowBg)) return;
  ImGui::TableSetupColumn("attack", ImGuiTableColumnFlags_WidthStretch);
  ImGui::TableSetupColumn("reads", ImGuiTableColumnFlags_WidthStretch);
  ImGui::TableSetupColumn("", ImGuiTableColumnFlags_WidthFixed);
  std::optional<size_t> show, compare, drop;
  for (size_t i = 0; i < history_.size(); ++i) {
    const AttackRecord& r = history_[i];
    ImGui::PushID(r.id);
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    const bool shown = history_shown_ == static_cast<int>(i), compared = history_compared_ == static_cast<int>(i);
    wrappedf("%s%d %s", shown ? "> " : compared ? "= " : "  ", r.id, r.version.description.c_str());
    ImGui::TableNextColumn();
    if (r.version.check) {
      const Extraction& x = r.version.check->extraction;
      wrappedf("%s, %d invalid", x.robust && x.robust->intact ? "robust intact" : "robust lost", x.fragile.invalid_vertices);
    } else {
      ImGui::TextDisabled("not read");
    }
    ImGui::TableNextColumn();
    const std::string n = std::to_string(r.id);
    if (ImGui::SmallButton("show")) show = i;
    remember_item("show attack " + n);
    ImGui::SameLine();
    if (ImGui::SmallButton("compare")) compare = i;
    remember_item("compare attack " + n);
    ImGui::SameLine();
    if (ImGui::SmallButton("drop")) drop = i;
    remember_item("drop attack " + n);
    ImGui::PopID();
  }
  ImGui::EndTable();
  if (show) show_attack(*show);
  if (compare) compare_attack(*compare);
  if (drop) drop_attack(*drop);
}

json Viewer::settings_key(const Settings& s) {
  return {cli::params_to_json(s.params), s.robust, s.robust_hex, s.high_capacity, s.hc_text, s.fragile};
}

// Called once a frame, after the panels: a change that is no longer being typed becomes one undo step.
void Viewer::track_param_changes() {
  if (ImGui::IsAnyItemActive()) return;  // still typing or dragging: the step is taken when it ends
  json now = settings_key(settings_);
  if (now == settings_seen_key_) return;
  if (!settings_seen_key_.is_null()) {
    undo_.push_back(settings_seen_);
    if (undo_.size() > 100) undo_.erase(undo_.begin());
    redo_.clear();
  }
  settings_seen_ = settings_;
  settings_seen_key_ = std::move(now);
}

void Viewer::undo_params() {
  if (undo_.empty()) return log("nothing to undo");
  redo_.push_back(settings_);
  const std::string key = settings_.key;
  settings_ = undo_.back();
  settings_.key = key;  // the key is not a parameter: undo never brings an old one back
  undo_.pop_back();
  settings_seen_ = settings_;
  settings_seen_key_ = settings_key(settings_);
  fields_.reset();
  log("undone: the parameters as they were");
}

void Viewer::redo_params() {
  if (redo_.empty()) return log("nothing to redo");
  undo_.push_back(settings_);
  const std::string key = settings_.key;
  settings_ = redo_.back();
  settings_.key = key;
  redo_.pop_back();
  settings_seen_ = settings_;
  settings_seen_key_ = settings_key(settings_);
  fields_.reset();
  log("redone");
}

}  // namespace hwm::app
