// The shared reports (report/reports.h) of the watermarks: embedding, extraction, verification (JSON), and the
// informed reading's symmetry in words.
#include "report/reports.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "schemes/robust_coding.h"

namespace hwm::report {

using json = nlohmann::json;

// A binary payload used to pass as text, and its invalid UTF-8 made `hwm extract --json` fail in the JSON writer.
bool printable(const std::vector<std::uint8_t>& bytes) {
  for (size_t i = 0; i < bytes.size();) {
    const std::uint8_t c = bytes[i];
    if (c < 0x80) {
      if (c < 0x20 && c != '\n' && c != '\t' && c != '\r') return false;
      if (c == 0x7f) return false;
      ++i;
      continue;
    }
    // A multi-byte sequence: its length from the lead byte, continuation bytes 10xxxxxx, no overlong form.
    const int n = c >= 0xc2 && c <= 0xdf ? 1 : c >= 0xe0 && c <= 0xef ? 2 : c >= 0xf0 && c <= 0xf4 ? 3 : -1;
    if (n < 0 || i + n >= bytes.size()) return false;
    std::uint32_t cp = c & (0x3f >> n);
    for (int k = 1; k <= n; ++k) {
      if ((bytes[i + k] & 0xc0) != 0x80) return false;
      cp = (cp << 6) | (bytes[i + k] & 0x3f);
    }
    if ((n == 2 && cp < 0x800) || (n == 3 && (cp < 0x10000 || cp > 0x10ffff)) || (cp >= 0xd800 && cp <= 0xdfff)) return false;
    i += n + 1;
  }
  return true;
}

// As the high-capacity payload's (a framed payload only when its header says text).
std::optional<std::string> robust_text(const Bits& bits) {
  if (bits.empty() || bits.size() % 8 != 0) return std::nullopt;
  const std::vector<std::uint8_t> bytes = bytes_from_bits(bits);
  if (!printable(bytes)) return std::nullopt;
  return std::string(bytes.begin(), bytes.end());
}

std::string tolerance_text(const FragileSteps& s) {
  std::ostringstream o;
  if (!s.tolerant()) o << "none (" << s.storage << " storage, the paper's steps)";
  else if (s.storage == "class")  // found by trying the classes: what storage asked for it is not known
    o << "vertex moves up to " << s.tolerance << " (tolerance class " << s.tolerance_class << "), rho " << s.rho
      << ", lattice step " << s.lattice_step << ", gr ranges " << s.ratio_bin;
  else
    o << "vertex moves up to " << s.tolerance << " (" << s.storage << ", " << s.coordinate_error
      << " per coordinate, tolerance class " << s.tolerance_class << "), rho " << s.rho << ", lattice step "
      << s.lattice_step << ", gr ranges " << s.ratio_bin;
  return o.str();
}

json fragile_steps_json(const FragileSteps& s) {
  return {{"delta_theta", s.delta_theta}, {"delta_r", s.delta_r}, {"lattice_step", s.lattice_step},
          {"ratio_bin", s.ratio_bin}, {"rho", s.rho},
          {"tolerance", s.tolerance}, {"coordinate_error", s.coordinate_error}, {"storage", s.storage},
          {"tolerance_class", s.tolerance_class}};
}

json displacement_json(const Displacement& d) { return {{"max", d.max}, {"mean", d.mean}}; }

json survival_json(const CodedSurvival& s) {
  return {{"sigma", s.sigma},
          {"noise", s.noise_fraction},
          {"noise_percent", s.noise_fraction * 100},
          {"quantization_bits", s.quantize_bits > 0 ? json(s.quantize_bits) : json(nullptr)}};
}

static std::string hex_of(const std::vector<std::uint8_t>& bytes) { return bits_to_hex(bits_from_bytes(bytes)); }

// The high-capacity part of an embedding's report: the scheme's own fields beside the common ones.
static json hc_embed_json(const EmbedReport& r) {
  json j = {{"scheme", hc_scheme_name(r.hc.scheme)}, {"level", r.hc_level},     {"capacity_bits", r.hc_capacity_bits},
            {"used_bits", r.hc_used_bits},           {"displacement", displacement_json(r.hc_displacement)}};
  if (r.hc.scheme == HighCapacityOptions::Scheme::kPaper) {
    j["G"] = r.hc_group;
    j["groups_used"] = r.hc_groups_used;
    return j;
  }
  j["capacity_bytes"] = r.hc_capacity_bits / 8;
  j["coefficients"] = r.hc.coefficients;
  j["step"] = r.hc.step;
  j["max_step"] = r.hc.max_step;
  j["compensation"] = r.hc.compensation;
  j["robustness_bits"] = r.hc.target_bits;
  j["robustness_met"] = r.hc.target_met;
  j["symbol_bits"] = r.hc.symbol_bits;
  j["copies"] = r.hc.copies;
  j["codewords"] = r.hc.codewords;
  j["survives"] = survival_json(r.hc.survives);
  return j;
}

json embed_json(const EmbedReport& r) {
  return {{"levels", r.levels},
          {"robust", {{"edges_used", r.robust_edges}, {"repetitions", r.robust_repetitions}, {"delta", r.robust_delta},
                      {"displacement", displacement_json(r.robust_displacement)}}},
          {"high_capacity", hc_embed_json(r)},
          {"fragile", {{"edges", r.fragile_edges},
                       {"unguaranteed_edges", r.fragile_unguaranteed},
                       {"unmarked_edges", r.fragile_unmarked},
                       {"delta_theta", r.fragile_steps.delta_theta},
                       {"delta_r", r.fragile_steps.delta_r},
                       {"steps", fragile_steps_json(r.fragile_steps)},
                       {"displacement", displacement_json(r.fragile_displacement)}}},
          {"displacement", displacement_json(r.total_displacement)},
          {"unrepresentable_points", r.unrepresentable}};
}

json fragile_json(const FragileVerification& v, bool with_ids) {
  json j = {{"valid_edges", v.valid_edges},
            {"invalid_edges", v.invalid_edges},
            {"valid_vertices", v.valid_vertices},
            {"invalid_vertices", v.invalid_vertices},
            {"structure_lost_vertices", v.structure_lost_vertices},
            {"partial", v.partial},
            {"steps", fragile_steps_json(v.steps)},
            {"found", v.found},
            {"steps_source", v.steps_source},
            {"tolerance_class", v.steps.tolerance_class},
            {"step_candidates", v.candidates},
            {"scale", v.scale},
            {"tolerance", v.steps.tolerance},
            {"storage", v.steps.storage}};
  if (with_ids) j["invalid_vertex_ids"] = v.invalid_vertex_ids;
  return j;
}

static json robust_json(const RobustExtraction& r, int robust_bits) {
  json j = {{"bits", bits_to_hex(r.bits)},
            {"payload_bits", r.frame_bits > 0 ? static_cast<int>(r.bits.size()) : robust_bits},
            {"frame_bits", r.frame_bits > 0 ? json(r.frame_bits) : json(nullptr)},
            {"repetitions", r.repetitions},
            {"margins", r.margins},
            {"confidence", r.soft},
            {"correlation", r.correlation ? json(*r.correlation) : json(nullptr)},
            {"ber", r.ber ? json(*r.ber) : json(nullptr)},
            {"score", r.score},
            {"intact", r.checked ? json(r.intact) : json(nullptr)},
            {"hypotheses", r.hypotheses},
            {"erased_edges", r.erased_edges},
            {"bits_read", r.bits_read}};
  // Framed, the header says whether the payload is text; unframed, bytes that read as text are shown as text.
  if (r.checked && r.intact) {
    if (r.frame_bits > 0) j["kind"] = r.text ? "text" : "hex";
    if (r.frame_bits == 0 || r.text)
      if (const auto text = robust_text(r.bits)) j["text"] = *text;
  }
  if (!r.frame_problem.empty()) j["frame_problem"] = r.frame_problem;
  if (r.seed_candidate >= 0) j["seed_candidate"] = r.seed_candidate;
  j["smoothing_undone"] = r.smoothing_undone;
  // The chance that this reading would report an intact payload with a wrong key or on an unmarked mesh: each
  // hypothesis decoded is one try of the 40-bit keyed check (union bound), docs/robust_sync.md.
  if (r.checked) {
    j["false_positive_bound"] = robust_false_positive_bound(r.hypotheses);
    j["check_bits"] = kRobustCheckBits;
    j["punctured"] = r.punctured;
  }
  return j;
}

// The symmetry the registration found and how the pose among its images was chosen, in words ("" when the
// reference has none): the CLI's and the viewer's informed reports.
std::string symmetry_text(const InformedExtraction& x) {
  const Registration& r = x.registration;
  if (r.symmetries.empty()) return {};
  auto axis_text = [](const Vec3& a) {
    char t[96];
    std::snprintf(t, sizeof t, "(%.3f, %.3f, %.3f)", a.x + 0.0, a.y + 0.0, a.z + 0.0);
    return std::string(t);
  };
  std::ostringstream o;
  if (r.symmetries.front().continuous) {
    o << "the reference is a surface of revolution about " << axis_text(r.symmetries.front().axis);
    if (x.turn_found)
      o << "; only the mark tells the angle: " << x.turns_screened << " turns screened, the mark found "
        << x.turn_deg << " degrees about the axis from the registration's pose";
    else if (x.turns_screened > 0)
      o << "; only the mark tells the angle: " << x.turns_screened << " turns screened, " << x.poses_read
        << " poses read, none verified";
    else
      o << "; the registration's pose read (one of its turns fitted the reference)";
    return o.str();
  }
  // The turns found, grouped by axis.
  std::vector<std::pair<Vec3, std::string>> axes;
  for (const Symmetry& s : r.symmetries) {
    auto it = std::find_if(axes.begin(), axes.end(), [&](const auto& a) { return std::abs(dot(a.first, s.axis)) > 0.99; });
    if (it == axes.end()) {
      axes.emplace_back(s.axis, "");
      it = axes.end() - 1;
    }
    char deg[32];
    std::snprintf(deg, sizeof deg, "%s%g", it->second.empty() ? "" : ", ", s.angle_deg);
    it->second += deg;
  }
  o << "the reference nearly maps onto itself under " << r.symmetries.size() << " rotation"
    << (r.symmetries.size() == 1 ? "" : "s");
  for (const auto& [a, degs] : axes) o << "; about " << axis_text(a) << " by " << degs << " degrees";
  o << "; " << x.poses_read << " of " << r.alternatives.size() + 1 << " candidate poses read";
  if (x.pose > 0) o << ", the mark found at pose " << x.pose;
  return o.str();
}

json informed_json(const InformedExtraction& x, int robust_bits) {
  const Registration& r = x.registration;
  json g = {{"scale", r.transform.scale},
            {"rotation", r.transform.rotation},
            {"translation", {r.transform.translation.x, r.transform.translation.y, r.transform.translation.z}},
            {"rms_residual", r.rms_residual},
            {"overlap", r.overlap},
            {"scale_correction", r.scale_correction},
            {"candidates", r.candidates},
            {"matched", x.matched},
            {"time_ms", x.registration_ms}};
  if (x.matched) {
    g["resampled"] = x.resampling.by_ray + x.resampling.by_closest;
    g["resampled_by_ray"] = x.resampling.by_ray;
    g["resampled_by_closest_point"] = x.resampling.by_closest;
    g["erased"] = x.resampling.erased_count;
    g["resampling_ms"] = x.resampling_ms;
    // Symmetric shapes: the reference's symmetries found, the poses nearly as good as the winner,
    // which of them was read (0: the winner) and how many were.
    json sym = json::array();
    for (const Symmetry& s : r.symmetries) {
      json e = {{"axis", {s.axis.x, s.axis.y, s.axis.z}}, {"angle_deg", s.angle_deg}, {"rms_residual", s.rms_residual},
                {"continuous", s.continuous}};
      if (s.continuous) e["center"] = {s.center.x, s.center.y, s.center.z};
      sym.push_back(e);
    }
    g["symmetries"] = sym;
    // A continuous symmetry: the turns about its axis screened by the mark, and the one that read (null: none).
    g["turns_screened"] = x.turns_screened;
    g["turn_deg"] = x.turn_found ? json(x.turn_deg) : json(nullptr);
    g["alternatives"] = r.alternatives.size();
    g["poses_refined"] = r.poses_refined;
    g["pose"] = x.pose;
    g["poses_read"] = x.poses_read;
    g["poses_skipped"] = x.poses_skipped;
  } else {
    g["mismatch"] = x.mismatch;
  }
  json j = {{"levels", x.levels}, {"registration", g}, {"reading", x.reading}, {"reference_read", x.reference_read}};
  if (x.robust) {
    j["robust"] = robust_json(*x.robust, robust_bits);
    j["robust"]["time_ms"] = x.detection_ms;
  } else {
    j["robust"] = {{"error", x.matched ? x.robust_error : x.mismatch}, {"correlation", nullptr}, {"ber", nullptr}};
  }
  return j;
}

json extraction_json(const Extraction& x, int robust_bits) {
  json j;
  j["levels"] = x.levels;
  if (x.robust) {
    j["robust"] = robust_json(*x.robust, robust_bits);
  } else {
    j["robust"] = {{"error", x.robust_error}, {"correlation", nullptr}, {"ber", nullptr}};
  }
  if (x.high_capacity) {
    const HighCapacityExtraction& h = *x.high_capacity;
    json hc = {{"scheme", hc_scheme_name(h.scheme)}, {"level", h.level}, {"intact", h.payload.intact},
               {"capacity_bits", h.capacity_bits}, {"hypotheses", h.hypotheses},
               {"false_positive_bound", h.false_positive_bound}};
    if (h.scheme == HighCapacityOptions::Scheme::kPaper) {
      hc["groups_read"] = h.groups_read;
    } else if (h.payload.intact) {
      hc["seed_candidate"] = h.seed_candidate;
      hc["symbol_bits"] = h.symbol_bits;
      hc["copies"] = h.copies;
      hc["corrected_bytes"] = h.corrected_bytes;
      hc["step_index"] = h.step_index;
      hc["erased_bytes"] = h.erased_bytes;
    }
    if (h.payload.intact) {
      hc["hex"] = hex_of(h.payload.bytes);
      if (printable(h.payload.bytes)) hc["text"] = std::string(h.payload.bytes.begin(), h.payload.bytes.end());
      hc["bytes"] = h.payload.bytes.size();
    } else {
      hc["problem"] = h.payload.problem;
    }
    j["high_capacity"] = hc;
  } else {
    j["high_capacity"] = {{"intact", false}, {"error", x.hc_error}};
  }
  j["fragile"] = fragile_json(x.fragile, true);
  return j;
}

}  // namespace hwm::report
