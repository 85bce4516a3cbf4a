// The Attack panel: global, local and connectivity attacks of the watermarked mesh.
#include "viewer/viewer_impl.h"

namespace hwm::app {

void Viewer::draw_attack() {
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

}  // namespace hwm::app
