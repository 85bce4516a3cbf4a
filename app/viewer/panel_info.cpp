// The Info panel: the mesh, its levels, J and the capacities; the remesh form for an irregular mesh, and
// after a remesh its quality report.
#include "viewer/viewer_impl.h"

namespace hwm::app {

void Viewer::draw_info() {
  if (!loaded_) return ImGui::TextDisabled("no mesh");
  const MeshStats& s = loaded_->stats;
  wrappedf("%s", loaded_->path.c_str());
  ImGui::Text("V %d  F %d  E %d  genus %d  boundary loops %d", s.vertices, s.faces, s.edges, s.genus, s.boundary_loops);
  if (!loaded_->semiregular) {
    ImGui::TextColored(ImVec4(1, 0.5f, 0.3f, 1), "not semiregular");
    wrappedf("%s", s.reason.c_str());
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
    wrappedf("capacity: computed with the last accepted values (%s)", fields_.errors().begin()->second.c_str());
  }
  const Capacities c = capacities(*loaded_->hierarchy, settings_.params);
  const int J = settings_.params.max_levels > 0 ? std::min(settings_.params.max_levels, s.levels) : s.levels;
  // Extraction finds J by itself (extract_at_any_level), as hwm extract does; --max-levels only forces one.
  wrappedf("J = %d (%s): the robust mark's level; extraction finds it by itself", J,
           levels_auto_ ? "chosen for the payloads, as hwm embed chooses it"
           : settings_.params.max_levels < 0 ? "all levels" : "as set");
  wrappedf("capacity: robust %d edges, fragile %d edges", c.robust_edges, c.fragile_edges);
  if (c.hc_bits >= 0) wrappedf("high-capacity: %lld bits (%lld bytes) at level %d", c.hc_bits, c.hc_bits / 8, c.hc_level);
  else wrappedf("high-capacity: %s", c.hc_problem.c_str());
  if (remesh_report_) draw_remesh_report();
}

void Viewer::draw_remesh() {
  ImGui::Separator();
  ImGui::TextUnformatted(remesh_report_ ? "Remesh the same input again" : "Remesh into a semiregular mesh");
  ImGui::Checkbox("auto base size", &remesh_auto_);
  tooltip("Search the smallest base size, from the one below and 1.5x larger each try, that meets every target, within the time budget");
  if (remesh_auto_) {
    input_int("first base size", &remesh_.base_vertices, "The first size tried");
    input_double("budget s", &remesh_search_.budget_s, "No try starts that would end past this many seconds (estimated from the last)");
  } else {
    input_int("base vertices", &remesh_.base_vertices, "Vertices of the base mesh after quadric simplification");
  }
  input_int("levels J", &remesh_.levels, "1-to-4 refinements over the base; the robust mark lives at level J");
  input_int("passes", &remesh_.passes, "Relaxation, coverage, untangling, angle and fold repair passes after the mapping from the base");
  input_int("untangling rounds", &remesh_.iterations, "At most this many untangling rounds per pass");
  input_double("min angle floor", &remesh_.min_angle_deg, "Degrees: no move takes a triangle's smallest angle below it, at any level; also a target");
  double hd = remesh_.max_hd * 100, rms = remesh_.max_rms * 100;
  if (input_double("max HD %", &hd, "Target: two-sided Hausdorff distance, percent of the input's bounding-box diagonal")) remesh_.max_hd = hd / 100;
  if (input_double("max RMS %", &rms, "Target: two-sided RMS distance, percent of the diagonal")) remesh_.max_rms = rms / 100;
  ImGui::Checkbox("normalize first", &remesh_normalize_);
  ImGui::BeginDisabled(runner_.busy());
  if (ImGui::Button("Remesh")) remesh_job();
  ImGui::EndDisabled();
}

void Viewer::draw_remesh_report() {
  const RemeshReport& r = *remesh_report_;
  ImGui::Separator();
  if (!ImGui::CollapsingHeader("Remesh report", ImGuiTreeNodeFlags_DefaultOpen)) return;
  wrappedf("%d base vertices%s, J = %d, %d vertices, %.1f s", r.base_vertices, r.tried.empty() ? "" : " (auto)", r.levels,
           r.vertices, r.ms / 1000);
  wrappedf("HD %.3g%%, RMS %.3g%% of the diagonal; min angle %.3g deg (mean of minima %.3g), aspect max %.3g", r.hd_relative * 100,
           r.rms_relative * 100, r.min_angle_deg, r.mean_min_angle_deg, r.max_aspect);
  static const float kGood[4] = {0.45f, 0.85f, 0.45f, 1}, kBad[4] = {1, 0.45f, 0.35f, 1};
  if (r.targets_met()) {
    wrapped("every target met (HD, RMS, no flipped triangle, the angle floor, at every level)", kGood);
  } else {
    std::string m;
    for (const std::string& x : r.missed) m += (m.empty() ? "" : ", ") + x;
    wrapped("targets missed: " + m + (r.tried.empty() ? "; try the auto base size below" : ""), kBad);
  }
  if (ImGui::BeginTable("remesh_levels", 5, ImGuiTableFlags_Borders | ImGuiTableFlags_SizingFixedFit)) {
    for (const char* h : {"level", "V", "min angle", "max aspect", "flipped"}) ImGui::TableSetupColumn(h);
    ImGui::TableHeadersRow();
    for (const LevelQuality& q : r.level_quality) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn(), ImGui::Text("%d", q.level);
      ImGui::TableNextColumn(), ImGui::Text("%d", q.vertices);
      ImGui::TableNextColumn(), ImGui::Text("%.3g", q.min_angle_deg);
      ImGui::TableNextColumn(), ImGui::Text("%.3g", q.max_aspect);
      ImGui::TableNextColumn(), ImGui::Text("%d", q.flipped);
    }
    ImGui::EndTable();
  }
  for (const RemeshTry& t : r.tried)
    wrappedf("tried %d base vertices: HD %.3g%%, RMS %.3g%%, min angle %.3g, %d flipped, %.1f s%s", t.base_vertices, t.hd_relative * 100,
             t.rms_relative * 100, t.min_angle_deg, t.flipped, t.ms / 1000, t.met ? " (meets the targets)" : "");
  if (remesh_input_) draw_remesh();
}

}  // namespace hwm::app
