// The Attack panel: global, local and connectivity attacks of the watermarked mesh.
#include "viewer/viewer_impl.h"

#include <cmath>

namespace hwm::app {

namespace {
// The attack fields' checks, in the field's own words (the library's messages name the command-line flags).
CommitFields::Check at_least(const std::string& label, double lo, const char* what) {
  return [label, lo, what](double v) {
    return std::isfinite(v) && v >= lo ? std::string() : label + " must be " + what + ", not " + field_text(v, false);
  };
}
CommitFields::Check within(const std::string& label, double lo, double hi, bool hi_open, const char* what) {
  return [=](double v) {
    return std::isfinite(v) && v >= lo && (hi_open ? v < hi : v <= hi) ? std::string()
                                                                        : label + " must be " + what + ", not " + field_text(v, false);
  };
}
CommitFields::Check finite(const std::string& label) {
  return [label](double v) { return std::isfinite(v) ? std::string() : label + " must be a finite number"; };
}
// A committed real or integer field of the attack (CommitFields: applied on Enter or leaving the field).
bool real_field(CommitFields& f, const char* label, double* v, const CommitFields::Check& c, const char* help, double step) {
  return f.field(label, v, false, c, help, step);
}
bool integer_field(CommitFields& f, const char* label, int* v, const CommitFields::Check& c, const char* help) {
  double d = *v;
  const bool changed = f.field(label, &d, true, c, help, 1);
  if (changed) *v = static_cast<int>(d);
  return changed;
}
}  // namespace

void Viewer::draw_attack() {
  draw_global_attacks();
  ImGui::Separator();
  draw_local_attacks();
  ImGui::Separator();
  draw_connectivity_attacks();
  draw_apply_attack();
  ImGui::Separator();
  draw_history();
}

// The seed, reordering, similarity, noise, smoothing, quantisation and rounding.
void Viewer::draw_global_attacks() {
  AttackOptions& a = attack_;
  CommitFields& f = attack_fields_;
  {
    double seed = static_cast<double>(a.seed);
    if (f.field("seed", &seed, true, within("seed", 0, 4294967295.0, false, "an integer from 0 to 4294967295"),
                "The attacks' random stream (noise, similarity, reordering)", 1))
      a.seed = static_cast<std::uint64_t>(seed);
  }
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
    real_field(f, "angle (deg)", &g.angle_deg, finite("angle (deg)"), "Rotation angle about the axis, degrees", 5);
    if (ImGui::InputScalarN("translate", ImGuiDataType_Double, tr, 3)) g.translation = {tr[0], tr[1], tr[2]};
    real_field(f, "scale", &g.scale, [](double v) { return std::isfinite(v) && v > 0 ? "" : "scale must be positive, not " + field_text(v, false); },
         "Uniform scale factor (> 0)", 0.1);
  }
  real_field(f, "noise", &a.noise, at_least("noise", 0, "a number >= 0"),
       "Uniform noise amplitude, fraction of the mean vertex-to-centre distance (0.0025 = 0.25%)", 0.0005);
  int kind = static_cast<int>(a.noise_kind);
  if (ImGui::Combo("noise kind", &kind, "uniform\0gaussian\0binary\0")) a.noise_kind = static_cast<NoiseKind>(kind);
  tooltip("uniform in [-A d, A d], Gaussian with sigma A d, or binary +-A d (Fig. 12(b)); also for local noise");
  integer_field(f, "smooth", &a.smooth, within("smooth", 0, 1000000, false, "an integer from 0 to 1000000"),
          "Laplacian smoothing iterations (uniform weights, simultaneous update)");
  real_field(f, "lambda", &a.lambda, within("lambda", 0, 1, false, "a number in [0, 1]"), "Laplacian smoothing factor lambda (the paper: 0.10)", 0.01);
  integer_field(f, "quantize", &a.quantize, within("quantize", 0, 30, false, "0 (none) or 1 to 30 bits"), "Quantisation bits (0: none)");
  int qm = a.quantize_mode == QuantizeMode::kBBox;
  if (ImGui::Combo("quantize mode", &qm, "center\0bbox\0")) a.quantize_mode = qm ? QuantizeMode::kBBox : QuantizeMode::kCenter;
  integer_field(f, "precision##attack", &a.precision, within("precision", 0, 17, false, "0 (none) or 1 to 17 digits"),
          "Round every coordinate to N significant digits (0: none)");
}

// Noise, a pull or a rotation inside a region around a centre vertex (Fig. 12).
void Viewer::draw_local_attacks() {
  AttackOptions& a = attack_;
  CommitFields& f = attack_fields_;
  real_field(f, "local noise", &a.local_noise, at_least("local noise", 0, "a number >= 0"), "Noise inside the region only (Fig. 12(b))", 0.0005);
  real_field(f, "local pull", &a.local_pull, finite("local pull"), "Pull the region along the centre's normal with a smooth falloff (Fig. 12(c))", 0.01);
  real_field(f, "local rotate", &a.local_rotate, finite("local rotate"), "Rotate the region rigidly, degrees (Fig. 12(d))", 1);
  // Narrower than the other fields, so that the Pick button beside it stays inside the panel.
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.45f);
  const int n = versions_[kOriginal].mesh ? versions_[kOriginal].mesh->num_vertices() : 0;
  integer_field(f, "centre vertex", &a.region.center,
          [n](double v) {
            return v == -1 || (v >= 0 && v < n) ? std::string()
                                                : "centre vertex must be -1 (none) or a vertex from 0 to " + std::to_string(n - 1) +
                                                      ", not " + field_text(v, true);
          },
          "The region's centre; shift+click on the mesh or press Pick");
  ImGui::SameLine();
  if (button(picking_ ? "click..." : "Pick")) picking_ = !picking_;
  real_field(f, "radius", &a.region.radius, at_least("radius", 0, "a number >= 0"), "Region radius in mesh units", 0.01);
}

// Crop, simplification, subdivision.
void Viewer::draw_connectivity_attacks() {
  AttackOptions& a = attack_;
  CommitFields& f = attack_fields_;
  real_field(f, "crop", &a.crop, within("crop", 0, 1, true, "a fraction in [0, 1)"), "Remove this fraction of the bounding box along its longest axis", 0.05);
  real_field(f, "simplify", &a.simplify, within("simplify", 0, 1, true, "a vertex ratio in [0, 1)"), "Quadric simplification to this vertex ratio", 0.05);
  int sub = a.subdivide == "midpoint" ? 1 : (a.subdivide == "loop" ? 2 : 0);
  if (ImGui::Combo("subdivide", &sub, "none\0midpoint\0loop\0")) a.subdivide = sub == 1 ? "midpoint" : (sub == 2 ? "loop" : "");
}

// Apply, or the reason it cannot be applied yet.
void Viewer::draw_apply_attack() {
  const AttackOptions& a = attack_;
  const CommitFields& f = attack_fields_;
  const bool local = a.local_noise > 0 || a.local_pull != 0 || a.local_rotate != 0;
  std::string why;
  if (!f.errors().empty()) why = "fix " + f.errors().begin()->first.substr(0, f.errors().begin()->first.find("##")) + " first";
  else if (local && (a.region.center < 0 || !(a.region.radius > 0)))
    why = "a local attack needs a centre vertex (Pick, or shift+click) and a radius > 0";
  else if (!a.any()) why = "set an attack above";
  else if (!versions_[kOriginal].mesh) why = "load a mesh first";
  ImGui::BeginDisabled(runner_.busy() || !why.empty());
  if (button("Apply attack")) attack();
  ImGui::EndDisabled();
  tooltip("Attacks the watermarked mesh (or the original when nothing is embedded), then extracts and verifies");
  // Its own line, always drawn (one line, the whole reason in its tooltip), so a reason moves nothing.
  one_line(why.empty() ? "ready" : why, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
}

}  // namespace hwm::app
