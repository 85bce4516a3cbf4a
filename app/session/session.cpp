#include "session/session.h"

#include <chrono>
#include <cstdio>

#include "core/error.h"
#include "engine/colormap.h"
#include "core/stopwatch.h"
#include "io/mesh_io.h"
#include "metrics/msdm.h"
#include "report/reports.h"

namespace hwm::app {

EmbedRequest Settings::request() const {
  EmbedRequest r;
  // In its frame (payload.h), as hwm embed writes it, except under the paper's scheme.
  if (robust) set_robust_payload(r, bits_from_hex(robust_hex), RobustKind::kHex, params.robust);
  if (high_capacity) r.high_capacity = std::vector<std::uint8_t>(hc_text.begin(), hc_text.end());
  r.fragile = fragile;
  return r;
}

Keys Settings::keys() const { return Keys::from_passphrase(key); }

LoadedMesh describe_mesh(Mesh mesh, const std::string& path, const WatermarkParams& params) {
  LoadedMesh l;
  l.path = path;
  l.mesh = std::move(mesh);
  auto h = std::make_shared<Hierarchy>(analyze(l.mesh, analysis_options(params)));
  l.stats = mesh_stats(l.mesh, *h);
  l.semiregular = h->num_levels() >= 1;
  l.capacities = capacities(*h, params);
  l.hierarchy = std::move(h);
  return l;
}

LoadedMesh load_mesh_file(const std::string& path, const WatermarkParams& params, Progress& progress) {
  auto asset = std::make_shared<MeshAsset>();
  ReadOptions ro;
  ro.primitive_filter = has_semiregular_levels;  // a glTF's primitive as the command line picks it
  Mesh m = read_asset(path, ro, *asset);
  progress.update(0.5);
  LoadedMesh l = describe_mesh(std::move(m), path, params);
  for (const auto& c : surface_colors(*asset, l.mesh, l.texture_note)) l.texture.insert(l.texture.end(), c.begin(), c.end());
  l.asset = std::move(asset);
  progress.update(1.0);
  return l;
}

void save_version(const LoadedMesh& source, const Mesh& mesh, const std::string& path, const WriteOptions& wo,
                  std::vector<std::string>* notes) {
  write_version(source.asset.get(), source.mesh, mesh, path, wo, notes);
}

LoadedMesh remesh_mesh(const Mesh& input, const std::string& path, const RemeshOptions& o, bool normalize,
                       const WatermarkParams& params, RemeshReport& report, Progress& progress, const AutoBase* automatic) {
  Mesh in = input;
  if (normalize) normalize_to_unit_sphere(in);
  return describe_mesh(automatic ? remesh_auto(in, o, *automatic, &report, progress) : remesh(in, o, &report, progress), path,
                       params);
}

std::vector<float> to_floats(const std::vector<double>& v) { return std::vector<float>(v.begin(), v.end()); }

std::map<std::string, std::vector<float>> displacement_maps(const EmbedReport& r) {
  return {{"robust", to_floats(r.robust_field)},
          {"high_capacity", to_floats(r.hc_field)},
          {"fragile", to_floats(r.fragile_field)},
          {"total", to_floats(r.total_field)}};
}

Embedded embed_mesh(const Mesh& original, const Settings& s, Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const EmbedRequest req = s.request();
  const Keys keys = s.keys();
  // The analysis takes the first fifth of the bar and the marks the rest, so that the bar only grows.
  progress.set_range(0, 0.2);
  Hierarchy h = analyze_semiregular(original, "the mesh", 1, analysis_options(s.params), progress);
  progress.update(1);
  WatermarkParams params = s.params;
  if (params.max_levels < 0 && (req.robust || req.high_capacity)) {  // as hwm embed chooses J
    if (const std::string why = no_level_fits(h, req, params); !why.empty()) throw ParameterError(why);
    params.max_levels = automatic_levels(h, req, params);
    h.truncate(params.max_levels);
  }
  Embedded e;
  progress.set_range(0.2, 1);
  e.report = embed_watermarks(h, req, keys, params, progress);
  progress.set_range(0, 1);
  e.mesh = original;
  e.mesh.points = h.levels[0].points;
  e.mesh.colors.clear();
  e.ms = ms_since(t0);
  return e;
}

namespace {
// The robust payload the settings expect (when the robust mark is on) and its length in bits.
std::optional<Bits> expected_payload(const Settings& s, int& bits) {
  bits = is_paper_mode(s.params.robust) ? s.params.robust_bits : 0;  // 0: read the robust frame
  if (!s.robust) return std::nullopt;
  Bits e = bits_from_hex(s.robust_hex);
  bits = is_paper_mode(s.params.robust) ? static_cast<int>(e.size()) : 0;  // 0: read the frame
  return e;
}
}  // namespace

MarksRead read_marks(const Mesh& mesh, const Settings& s, Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const Keys keys = s.keys();
  int bits = 0;
  const std::optional<Bits> expected = expected_payload(s, bits);
  progress.set_range(0, 0.5);
  const Hierarchy h = analyze(mesh, analysis_options(s.params), progress);
  progress.update(1);
  progress.set_range(0, 1);
  progress.update(0.5);
  MarksRead c;
  if (h.num_levels() >= 1) {
    c.extraction = extract_at_any_level(h, keys, s.params, bits, expected, progress);
  } else {
    // Not semiregular everywhere (cut, edited): the robust and high-capacity marks need the whole structure;
    // the fragile mark authenticates the intact part and reports the rest as structure lost.
    c.extraction.levels = 0;
    c.extraction.robust_error = c.extraction.hc_error = "the mesh lost its semiregular structure (" + h.stop_reason + ")";
    c.extraction.fragile = authenticate_fragile(mesh, "the mesh", keys, s.params);
  }
  c.json = report::extraction_json(c.extraction, bits);
  c.invalid.resize(mesh.points.size());
  const FragileVerification& fv = c.extraction.fragile;
  for (size_t i = 0; i < c.invalid.size(); ++i)
    c.invalid[i] = !fv.vertex_lost.empty() && fv.vertex_lost[i] ? engine::kAuthLost
                   : fv.vertex_valid[i]                          ? engine::kAuthValid
                                                                 : engine::kAuthInvalid;
  c.ms = ms_since(t0);
  c.json["time_ms"] = c.ms;
  progress.update(1.0);
  return c;
}

InformedMarksRead read_marks_informed(const Mesh& suspect, const Mesh& reference, const Settings& s, Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const Keys keys = s.keys();
  int bits = 0;
  const std::optional<Bits> expected = expected_payload(s, bits);
  validate_soup(suspect, "the suspect");
  const Hierarchy h = analyze_semiregular(reference, "the reference", 1, analysis_options(s.params));
  InformedMarksRead c;
  c.extraction = extract_informed(suspect, reference, h, keys, s.params, bits, expected, {}, progress);
  c.json = report::informed_json(c.extraction, bits);
  if (c.extraction.matched) {
    c.aligned = suspect;
    for (Vec3& p : c.aligned.points) p = c.extraction.registration.transform.apply(p);
    const Resampling& r = c.extraction.resampling;
    c.distance.resize(r.erased.size());
    c.erased.resize(r.erased.size());
    for (size_t i = 0; i < r.erased.size(); ++i) {
      c.erased[i] = r.erased[i];
      c.distance[i] = r.erased[i] ? 0.0f : static_cast<float>(r.distance[i]);
    }
  }
  c.ms = ms_since(t0);
  c.json["time_ms"] = c.ms;
  return c;
}

Localisation localisation(const std::vector<std::uint8_t>& region, const std::vector<float>& invalid) {
  Localisation l;
  int outside = 0;
  for (size_t i = 0; i < invalid.size(); ++i) {
    const bool in = i < region.size() && region[i];
    const bool bad = invalid[i] > 0.5f;
    l.region += in;
    outside += !in;
    l.flagged += bad;
    l.true_positive += in && bad;
    l.false_positive += !in && bad;
  }
  l.tpr = l.region ? static_cast<double>(l.true_positive) / l.region : 0;
  l.fpr = outside ? static_cast<double>(l.false_positive) / outside : 0;
  return l;
}

Distortion measure_distortion(const Mesh& reference, const Mesh& mesh, bool perceptual, Progress& progress) {
  Distortion d;
  d.distance = mesh_distance(reference, mesh, {}, progress);
  if (perceptual) {
    const double a = d.distance.bbox_diagonal, b = bounding_box(mesh.points).diagonal();  // a: the reference's
    if (!(a > 0 && b > 0 && a < 100 * b && b < 100 * a)) {
      char why[200];
      std::snprintf(why, sizeof why, "MSDM / MSDM2 not measured: the bounding boxes' diagonals are %.3g and %.3g, "
                    "so their neighbourhoods would span the whole mesh", a, b);
      d.perceptual_skipped = why;
      perceptual = false;
    }
  }
  d.perceptual = perceptual;
  if (!perceptual) return d;
  if (same_connectivity(reference, mesh)) {
    const MsdmResult m = msdm(reference, mesh, {}, progress);
    d.msdm = m.msdm;
    d.msdm_local = to_floats(m.local);
  }
  progress.update(0.9);
  const Msdm2Result m2 = msdm2(reference, mesh, {}, progress);
  d.msdm2 = m2.msdm2;
  d.msdm2_original_to_degraded = m2.original_to_degraded;
  d.msdm2_degraded_to_original = m2.degraded_to_original;
  return d;
}

nlohmann::json distance_json(const MeshDistance& d) {
  return {{"hd", d.hd},           {"mrms", d.mrms},       {"hd_relative", d.hd / d.bbox_diagonal},
          {"mrms_relative", d.mrms / d.bbox_diagonal}, {"rms_ab", d.ab.rms}, {"rms_ba", d.ba.rms},
          {"mean_ab", d.ab.mean}, {"mean_ba", d.ba.mean}, {"max_ab", d.ab.max}, {"max_ba", d.ba.max},
          {"bbox_diagonal", d.bbox_diagonal}};
}

nlohmann::json distortion_json(const Distortion& d) {
  nlohmann::json j = distance_json(d.distance);
  if (d.msdm) j["msdm"] = *d.msdm;
  if (!d.perceptual_skipped.empty()) j["perceptual_skipped"] = d.perceptual_skipped;
  if (d.perceptual) {
    j["msdm2"] = d.msdm2;
    j["msdm2_original_to_degraded"] = d.msdm2_original_to_degraded;
    j["msdm2_degraded_to_original"] = d.msdm2_degraded_to_original;
  }
  return j;
}

}  // namespace hwm::app
