// The Results and Messages panels: embedding figures, what each version reads, the informed extraction.
#include "viewer/viewer_impl.h"

namespace hwm::app {

void Viewer::draw_results() {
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

void Viewer::draw_check(const Version& v) {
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

std::string Viewer::distortion_text(const Distortion& d) {
  char buf[256];
  const MeshDistance& m = d.distance;
  std::snprintf(buf, sizeof buf, "HD %.3g, MRMS %.3g (x1e-3 of the diagonal: %.3g / %.3g)", m.hd, m.mrms,
                1e3 * m.hd / m.bbox_diagonal, 1e3 * m.mrms / m.bbox_diagonal);
  std::string t = buf;
  if (d.msdm) std::snprintf(buf, sizeof buf, ", MSDM %.3f", *d.msdm), t += buf;
  if (d.perceptual) std::snprintf(buf, sizeof buf, ", MSDM2 %.3f", d.msdm2), t += buf;
  return t;
}

void Viewer::draw_informed() {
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

void Viewer::draw_messages() {
  ImGui::BeginChild("messages", ImVec2(0, 120), true);
  for (const auto& [m, err] : messages_) {
    if (err) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", m.c_str());
    else ImGui::TextWrapped("%s", m.c_str());
  }
  if (ImGui::GetScrollY() >= ImGui::GetScrollMaxY()) ImGui::SetScrollHereY(1.0f);
  ImGui::EndChild();
}

}  // namespace hwm::app
