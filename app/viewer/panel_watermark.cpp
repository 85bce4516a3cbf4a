// The Watermark panel: key, payloads and every parameter of the three marks; Embed and Extract.
#include "viewer/viewer_impl.h"

namespace hwm::app {

void Viewer::draw_watermark() {
  draw_params_toolbar();
  draw_key_and_levels();
  ImGui::Separator();
  draw_robust_settings();
  ImGui::Separator();
  draw_high_capacity_settings();
  ImGui::Separator();
  draw_fragile_settings();
  ImGui::Separator();
  draw_informed_and_metrics();
}

// Save / Load / Reset / Undo / Redo of the parameters, and the CLI commands of the current settings.
void Viewer::draw_params_toolbar() {
  if (ImGui::Button("Save params...")) {
    browser_save_ = kBrowseSaveParams;
    browser_.open(FileBrowser::Mode::kSave, "Save the parameters (no key): hwm embed / extract --params FILE");
  }
  tooltip("Writes the parameters as hwm embed --save-params does (JSON, no key), for --params on the command line");
  ImGui::SameLine();
  if (ImGui::Button("Load params...")) {
    browser_save_ = kBrowseLoadParams;
    browser_.open(FileBrowser::Mode::kOpen, "Load parameters (--params FILE.json)");
  }
  ImGui::SameLine();
  if (button("Reset")) reset_params();
  tooltip("Every parameter back to its default (docs/parameters.md); max levels back to automatic");
  ImGui::BeginDisabled(undo_.empty());
  if (button("Undo")) undo_params();
  ImGui::EndDisabled();
  tooltip("The parameters before the last change (Ctrl+Z); the key is not undone");
  ImGui::SameLine();
  ImGui::BeginDisabled(redo_.empty());
  if (button("Redo")) redo_params();
  ImGui::EndDisabled();
  tooltip("Ctrl+Y or Ctrl+Shift+Z");
  ImGui::SameLine();
  if (button("Copy CLI command")) copy_cli_commands();
  tooltip("Copies the hwm embed and hwm extract commands for the current settings, key included, to the clipboard: "
          "this executable's path, and a new output file (never one the viewer saved)");
  if (!copied_commands_.is_null() && ms_since(copied_at_) < 4000) {
    ImGui::SameLine();
    ImGui::TextColored(ImVec4(0.5f, 1, 0.5f, 1), "copied");
  }
}

// The key (hidden unless shown) and the analysis depth and output precision.
void Viewer::draw_key_and_levels() {
  static char key[256] = "";
  if (!key_init_) {
    std::snprintf(key, sizeof key, "%s", settings_.key.c_str());
    key_init_ = true;
  }
  if (ImGui::InputText("key", key, sizeof key, show_key_ ? 0 : ImGuiInputTextFlags_Password)) settings_.key = key;
  remember_item("key");
  tooltip("The secret passphrase: K_rob, K_hc, K_m1, K_theta, K_t_theta, K_m2, K_r and K_t_r derive from it (docs/keys.md)");
  ImGui::SameLine();
  ImGui::Checkbox("show##key", &show_key_);
  if (fields_.field("max_levels", settings_.params)) levels_auto_ = false;
  fields_.field("precision", settings_.params);
}

// The robust payload, checked as typed, and the robust mark's parameters and scheme.
void Viewer::draw_robust_settings() {
  WatermarkParams& w = settings_.params;
  ImGui::Checkbox("robust", &settings_.robust);
  char hex[129];
  std::snprintf(hex, sizeof hex, "%s", settings_.robust_hex.c_str());
  const std::string payload_problem = robust_payload_problem();
  if (!payload_problem.empty()) ImGui::PushStyleColor(ImGuiCol_FrameBg, kRefusedFrame);
  if (ImGui::InputText("payload (hex)", hex, sizeof hex)) settings_.robust_hex = hex;
  if (!payload_problem.empty()) ImGui::PopStyleColor();
  remember_item("payload (hex)");
  tooltip("The R-bit robust payload w_1..w_R (Section IV-A), hex");
  if (!payload_problem.empty()) {  // checked as typed, in the field's words, not at Embed in a popup
    ImGui::PushStyleColor(ImGuiCol_Text, kRefusedText);
    wrapped(payload_problem);
    ImGui::PopStyleColor();
  }
  if (settings_.robust_hex.size() > 16) {  // the field scrolls sideways: the whole value, wrapped, below it
    std::string grouped = std::to_string(4 * settings_.robust_hex.size()) + " bits:";
    for (size_t i = 0; i < settings_.robust_hex.size(); i += 8) grouped += " " + settings_.robust_hex.substr(i, 8);
    ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
    wrapped("  " + grouped);
    ImGui::PopStyleColor();
  }
  fields_.field("epsilon_rob", settings_.params, 1);
  fields_.field("alpha_rob", settings_.params, 0.05);
  fields_.field("robust_max_edges", settings_.params);
  {
    bool paper = is_paper_mode(w.robust);
    if (ImGui::Checkbox("paper's scheme", &paper)) {
      if (paper) {
        w.robust = paper_robust_mode(w.robust);
      } else {  // the defaults beyond the paper, keeping the quantiser's parameters and the edge cap
        RobustOptions ours;
        ours.epsilon = w.robust.epsilon;
        ours.alpha = w.robust.alpha;
        ours.max_edges = w.robust.max_edges;
        w.robust = ours;
      }
    }
    tooltip("The paper's robust scheme (length sort, majority vote, the WCV norm), or ours: topology sync, soft decoding, convolutional code where it fits, smoothed primitive (docs/robust_sync.md)");
    int prim = static_cast<int>(w.robust.primitive);
    if (ImGui::Combo("primitive", &prim, "norm\0smoothed\0")) w.robust.primitive = static_cast<RobustOptions::Primitive>(prim);
    tooltip("What the robust mark quantises: the norm of each coarsest WCV (the paper), or the norm of the WCV between means of the dense vertices within some rings (robust to noise, quantisation and smoothing)");
    if (w.robust.primitive == RobustOptions::Primitive::kSmoothed)
      fields_.field("rings", settings_.params);
    fields_.field("unsmooth", settings_.params);
  }
}

void Viewer::draw_high_capacity_settings() {
  ImGui::Checkbox("high-capacity", &settings_.high_capacity);
  char text[1024];
  std::snprintf(text, sizeof text, "%s", settings_.hc_text.c_str());
  if (ImGui::InputTextMultiline("##hc_text", text, sizeof text, ImVec2(-1, 40))) settings_.hc_text = text;
  remember_item("high-capacity text");
  tooltip("The high-capacity payload (Section V), framed with its length and a checksum");
  HighCapacityOptions& hc = settings_.params.hc;
  int scheme = static_cast<int>(hc.scheme);
  if (ImGui::Combo("hc scheme", &scheme, "coded\0paper\0")) hc.scheme = static_cast<HighCapacityOptions::Scheme>(scheme);
  remember_item("hc scheme");
  tooltip("coded: topology sync, dither modulation of the WCV's tangential components, convolutional and Reed-Solomon "
          "codes; survives noise and quantisation (docs/high_capacity.md). paper: Section V's permutation code");
  fields_.field("hc_level", settings_.params);
  if (hc.scheme == HighCapacityOptions::Scheme::kPaper) {
    fields_.field("G", settings_.params);
    fields_.field("epsilon_hc", settings_.params, 5);
  } else {
    fields_.field("hc_step", settings_.params, 0.0005);
    fields_.field("hc_robustness", settings_.params);
  }
}

// The fragile mark: M, the storage it must survive, and the paper's steps (only with the paper's scheme).
void Viewer::draw_fragile_settings() {
  WatermarkParams& w = settings_.params;
  ImGui::Checkbox("fragile", &settings_.fragile);
  fields_.field("M", settings_.params);
  {
    static const char* kStorages[] = {"default", "exact", "float32", "digits:7", "digits:6", "decimals:6"};
    const std::string current = storage_name(w.fragile.storage);
    int sel = 0;
    for (int i = 0; i < 6; ++i)
      if (current == kStorages[i]) sel = i;
    if (ImGui::Combo("storage", &sel, kStorages, 6)) w.fragile.storage = parse_storage(kStorages[sel], "storage");
    tooltip("The storage the fragile mark must survive untouched (docs/fragile.md): default covers float32, 7 "
            "significant digits and 6 decimals of a mesh in the unit sphere; exact tolerates nothing (the paper's steps)");
    ImGui::Checkbox("paper's fragile scheme", &w.fragile.paper);
    tooltip("The paper's theta / r quantisation with Delta_theta and Delta_r as given and nothing tolerated");
  }
  const bool paper_fragile = w.fragile.paper || (w.fragile.storage.kind == StorageSpec::Kind::kExact && w.fragile.tolerance <= 0);
  ImGui::BeginDisabled(!paper_fragile);
  fields_.field("delta_theta", settings_.params, 1);
  fields_.field("delta_r", settings_.params, 0.0005);
  fields_.field("alpha_theta", settings_.params, 0.01);
  fields_.field("alpha_r", settings_.params, 0.01);
  ImGui::EndDisabled();
  fields_.field("fragile_tolerance", settings_.params, 0.0001);
}

// The informed extraction's reference, and whether MSDM / MSDM2 are measured.
void Viewer::draw_informed_and_metrics() {
  input_text("reference", &reference_path_, "The owner's semiregular mesh (the watermarked or the original file) for the informed extraction; empty: the watermarked mesh in memory (docs/informed.md)");
  ImGui::BeginDisabled(runner_.busy() || !versions_[left_version_].mesh);
  if (ImGui::Button("Extract with reference")) extract_informed_job(left_version_);
  tooltip("Aligns the mesh shown on the left (any connectivity: decimated, remeshed, cut) to the reference, resamples it and reads the robust mark; shows the reference with the distance and erased maps beside the aligned suspect");
  ImGui::EndDisabled();
  ImGui::Checkbox("MSDM / MSDM2", &perceptual_);
  tooltip("After embedding and after each attack, also measure the perceptual distortion: MSDM when the connectivity is shared (its local values are the \"msdm\" map) and MSDM2 (docs/metrics.md). HD and MRMS are always measured");
}

std::string Viewer::robust_payload_problem() const {
  if (!settings_.robust) return "";
  if (settings_.robust_hex.empty()) return "payload (hex) must have 1 to 128 hexadecimal digits";
  try {
    bits_from_hex(settings_.robust_hex);
  } catch (const ParameterError& e) {
    return std::string("payload (hex): ") + e.what();
  }
  return "";
}

// Embed and Extract / verify, above the scrolling panels (they were below the fold at start-up), with the
// reason they are off on the same line (empty when they are on), so nothing moves when it appears.
void Viewer::draw_actions() {
  std::string why;
  if (runner_.busy()) why = "Embed is off while a job runs";
  else if (!fields_.errors().empty()) why = "Embed is off: " + find_parameter(fields_.errors().begin()->first)->label + " holds a refused value";
  else if (!robust_payload_problem().empty()) why = "Embed is off: the robust payload is not hexadecimal";
  else if (loaded_ && loaded_->semiregular && loaded_->hierarchy) {
    // What the embedding would refuse, said before the click (a J = 2 mesh has no level for the
    // high-capacity mark): the marks ticked, at the J in force or the one chosen automatically.
    try {
      const EmbedRequest req = settings_.request();
      const WatermarkParams& w = settings_.params;
      const Hierarchy& h = *loaded_->hierarchy;
      const int J = w.max_levels >= 0 ? std::min(w.max_levels, h.num_levels()) : automatic_levels(h, req, w);
      const std::string problem = embed_problem_at(h, req, w, J);
      if (!problem.empty()) why = "Embed is off: " + problem;
    } catch (const Error& e) {
      why = std::string("Embed is off: ") + e.what();
    }
  }
  else if (!loaded_) why = "Embed is off: load a mesh first";
  else if (!loaded_->semiregular) why = "Embed is off: not semiregular (remesh: Info)";
  ImGui::BeginDisabled(!why.empty());
  if (button("Embed")) embed();
  tooltip("Embeds the marks that are ticked in the Watermark panel into the loaded mesh, then measures and verifies it");
  ImGui::EndDisabled();
  ImGui::SameLine();
  // Reading needs no room for a payload: only a semiregular mesh, accepted fields and no running job.
  ImGui::BeginDisabled(runner_.busy() || !fields_.errors().empty() || !loaded_ || !loaded_->semiregular);
  if (button("Extract / verify")) extract_job(left_version_);
  tooltip("Extracts the robust and high-capacity marks and verifies the fragile mark of the mesh shown on the left");
  ImGui::EndDisabled();
  // Its own line, always: a reason appearing moves nothing.
  one_line(why.empty() ? "ready" : why, why.empty() ? ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled) : ImVec4(1, 0.6f, 0.4f, 1));
}

}  // namespace hwm::app
