// The Info panel: the mesh, its levels, J and the capacities; the remesh form for an irregular mesh.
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
  const Capacities c = capacities(*loaded_->hierarchy, settings_.params.wm);
  const int J = settings_.params.wm.max_levels > 0 ? std::min(settings_.params.wm.max_levels, s.levels) : s.levels;
  wrappedf("J = %d (%s): the robust mark's level; extraction needs --max-levels %d", J,
              levels_auto_ ? "chosen for the robust payload" : settings_.params.wm.max_levels < 0 ? "all levels" : "as set", J);
  wrappedf("capacity: robust %d edges, fragile %d edges", c.robust_edges, c.fragile_edges);
  if (c.hc_bits >= 0) wrappedf("high-capacity: %lld bits (%lld bytes) at level %d", c.hc_bits, c.hc_bits / 8, c.hc_level);
  else wrappedf("high-capacity: %s", c.hc_problem.c_str());
}

void Viewer::draw_remesh() {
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

}  // namespace hwm::app
