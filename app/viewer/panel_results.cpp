// The Results and Messages panels: embedding figures, what each version reads, the informed extraction.
#include "viewer/viewer_impl.h"

#include "report/reports.h"

namespace hwm::app {

namespace {
// `got` in groups of 8 hex digits, each digit green where it equals `want`'s and red elsewhere, on as many
// lines as the panel's width needs (a 512-bit payload is 128 digits: it used to run off the panel).
void draw_hex(const std::string& got, const std::string& want) {
  const float digit = ImGui::CalcTextSize("0").x, avail = ImGui::GetContentRegionAvail().x;
  const int groups_per_line = std::max(1, static_cast<int>((avail - 2 * digit) / (9 * digit)));
  ImGui::Indent(2 * digit);
  for (size_t g = 0; g * 8 < got.size(); ++g) {
    if (g % groups_per_line != 0) ImGui::SameLine(0, digit);
    for (size_t i = 8 * g; i < std::min(got.size(), 8 * g + 8); ++i) {
      if (i != 8 * g) ImGui::SameLine(0, 0);
      const bool ok = i < want.size() && std::tolower(want[i]) == got[i];
      ImGui::TextColored(ok ? ImVec4(0.5f, 1, 0.5f, 1) : ImVec4(1, 0.35f, 0.35f, 1), "%c", got[i]);
    }
  }
  ImGui::Unindent(2 * digit);
}
}  // namespace

void Viewer::draw_results() {
  if (report_) {
    wrappedf("embedding: %.1f ms, max displacement %.3g, mean %.3g", embed_ms_, report_->total_displacement.max,
                report_->total_displacement.mean);
    if (embed_distortion_) wrappedf("against the original: %s", distortion_text(*embed_distortion_).c_str());
    static const float kAmber[4] = {1, 0.75f, 0.3f, 1};
    for (const std::string& n : embed_notes(*report_)) wrapped("note: " + n);
    for (const std::string& w : embed_warnings(*report_)) wrapped("warning: " + w, kAmber);
  }
  // The original too once it was read: an opened file is version 0, and what it carries is the answer.
  for (int v = 0; v < 3; ++v) {
    if (!versions_[v].mesh || (v == kOriginal && !versions_[v].check)) continue;
    ImGui::Separator();
    if (v == kOriginal) {
      wrappedf("opened file (original): %s", versions_[v].description.c_str());
      remember_item("opened file reading");
    }
    else ImGui::TextUnformatted(v == 1 ? "watermarked" : versions_[v].description.c_str());
    draw_check(versions_[v]);
    if (v == 2 && attack_distortion_) wrappedf("attack: %s", distortion_text(*attack_distortion_).c_str());
  }
  draw_informed();
  draw_picked();
}

// The picked vertex (click on the mesh): recomputed only when the pick, its version or that version's
// extraction changes.
void Viewer::draw_picked() {
  if (picked_.vertex < 0 || picked_.version < 0) return;
  const Version& v = versions_[picked_.version];
  const std::string key = std::to_string(picked_.version) + "/" + std::to_string(picked_.vertex) + "/" +
                          std::to_string(v.generation) + "/" + (v.check ? "checked" : "-") + "/" + std::to_string(v.fields.size());
  if (key != picked_key_) {
    picked_readout_ = picked_json();
    picked_key_ = key;
  }
  ImGui::Separator();
  if (picked_readout_.is_null()) return ImGui::TextDisabled("picked vertex: no longer shown");
  const json& j = picked_readout_;
  const auto& p = j["position"];
  wrappedf("picked vertex %d of the %s mesh", j["vertex"].get<int>(), j["version"].get<std::string>().c_str());
  wrappedf("  position (%.6g, %.6g, %.6g)", p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
  if (j.contains("level")) wrappedf("  level %d: %s", j["level"].get<int>(), j["place"].get<std::string>().c_str());
  if (j.contains("values"))
    for (const auto& [name, value] : j["values"].items()) {
      if (name == "authentication") continue;
      wrappedf("  %s: %.4g", name.c_str(), value.get<double>());
    }
  if (j.contains("authentication")) {
    const json& a = j["authentication"];
    static const float kRed[4] = {1, 0.45f, 0.45f, 1}, kBlue[4] = {0.5f, 0.7f, 1, 1};
    const bool valid = a.value("valid", false), lost = a.value("structure_lost", false);
    wrapped("  " + a["why"].get<std::string>(), lost ? kBlue : valid ? nullptr : kRed);
  }
}

void Viewer::draw_check(const Version& v) {
  if (!v.check) return ImGui::TextDisabled("not extracted yet");
  const Extraction& x = v.check->extraction;
  if (x.robust) {
    const std::string got = bits_to_hex(x.robust->bits), want = settings_.robust ? settings_.robust_hex : "";
    ImGui::TextUnformatted("robust:");
    draw_hex(got, want);
    if (x.robust->correlation) ImGui::Text("  correlation %.3f, BER %.3f", *x.robust->correlation, *x.robust->ber);
    if (x.robust->checked)
      ImGui::Text(x.robust->smoothing_undone > 0 ? "  %s, after undoing %d smoothing iterations" : "  %s",
                  x.robust->intact ? "intact" : "not intact", x.robust->smoothing_undone);
  } else {
    wrappedf("robust: %s", x.robust_error.c_str());
  }
  if (x.high_capacity) {
    const auto& p = x.high_capacity->payload;
    if (p.intact) wrappedf("high-capacity: intact, \"%s\"", std::string(p.bytes.begin(), p.bytes.end()).c_str());
    else wrappedf("high-capacity: not intact (%s)", p.problem.c_str());
  } else {
    wrappedf("high-capacity: %s", x.hc_error.c_str());
  }
  if (x.fragile.partial)
    wrappedf("fragile: %d valid, %d invalid, %d structure lost vertices (not semiregular everywhere: the intact part was authenticated)", x.fragile.valid_vertices, x.fragile.invalid_vertices, x.fragile.structure_lost_vertices);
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
  if (!d.perceptual_skipped.empty()) t += "; " + d.perceptual_skipped;
  return t;
}

void Viewer::draw_informed() {
  if (!informed_) return;
  const InformedExtraction& x = informed_->extraction;
  ImGui::Separator();
  ImGui::TextUnformatted("informed extraction (with the reference)");
  const Registration& g = x.registration;
  wrappedf("  registration: scale %.4g, RMS residual %.3g%% of the diagonal, %.1f%% of the suspect's vertices on the "
           "reference surface", g.transform.scale, 100 * g.rms_residual, 100 * g.overlap);
  if (!x.matched) return ImGui::TextColored(ImVec4(1, 0.35f, 0.35f, 1), "  %s", x.mismatch.c_str());
  if (const std::string sym = report::symmetry_text(x); !sym.empty()) wrappedf("  symmetry: %s", sym.c_str());
  wrappedf("  %d reference vertices resampled, %d erased", x.resampling.by_ray + x.resampling.by_closest,
           x.resampling.erased_count);
  if (!x.robust) return wrappedf("  robust: %s", x.robust_error.c_str());
  // The payload as read, its digits that differ from the panel's payload (hex) marked as in the plain check;
  // the correlation is against that panel payload, which need not be the one embedded in this file.
  ImGui::TextUnformatted("  robust:");
  draw_hex(bits_to_hex(x.robust->bits), settings_.robust ? settings_.robust_hex : "");
  ImGui::Text("  %s", x.robust->intact ? "intact" : "not intact");
  if (x.robust->correlation)
    ImGui::Text("  correlation %.3f, BER %.3f against the panel's payload (hex)", *x.robust->correlation, *x.robust->ber);
  ImGui::Text("  %d of %d marked edges erased", x.robust->erased_edges, x.robust->edges_used);
}

void Viewer::draw_messages() {
  ImGui::BeginChild("messages", ImVec2(0, 120), true);
  static const float kRed[4] = {1, 0.4f, 0.4f, 1};
  for (const auto& [m, err] : messages_) wrapped(m, err ? kRed : nullptr);
  if (ImGui::GetScrollY() >= ImGui::GetScrollMaxY()) ImGui::SetScrollHereY(1.0f);
  overflow_px_ = std::max(overflow_px_, overflow_px());
  ImGui::EndChild();
}

}  // namespace hwm::app
