#include "batch/batch.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

#include "batch/eval_report.h"
#include "cli/attack_params.h"
#include "cli/commands.h"
#include "cli/json_values.h"
#include "core/error.h"
#include "core/stopwatch.h"
#include "engine/osmesa_context.h"
#include "engine/renderer.h"
#include "io/atomic_file.h"
#include "io/mesh_io.h"
#include "remesh/remesher.h"
#include "render/scene.h"
#include "session/session.h"
#include "report/reports.h"

namespace hwm::app {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

struct Version {
  Mesh mesh;
  std::map<std::string, std::vector<float>> fields;  // per-vertex maps available for renders
};

// The job summary's "embed": the embedding's report (report/reports.h) with the names this summary has
// always used beside it ("bits": the robust frame's length, "edges").
json embed_summary(const EmbedReport& r, double ms) {
  json j = report::embed_json(r);
  j["time_ms"] = ms;
  j["robust"]["bits"] = r.robust_bits;
  j["robust"]["edges"] = r.robust_edges;
  return j;
}

void log(bool quiet, const std::string& s) {
  if (!quiet) std::fprintf(stderr, "hwm batch: %s\n", s.c_str());
}

// A whole number of the remesh object (cli/json_values.h: a cast of 1e300 to int is undefined).
int remesh_int(const json& rj, const char* name, int fallback, const std::string& where) {
  try {
    return cli::json_int(rj, name, fallback, -1000000000, 1000000000);
  } catch (const InvalidParameter& e) {
    throw e.within(where, "remesh");
  }
}

// The "remesh" object: the options, "base_vertices" a number or "auto" (then `automatic` is set, with
// "budget_s"), the targets, "allow_missed" (the default) and "strict".
RemeshOptions remesh_options_from_json(const json& rj, const std::string& where, std::optional<AutoBase>* automatic = nullptr) {
  if (!rj.is_object()) throw InvalidParameter(where + ": \"remesh\" must be an object");
  static const std::set<std::string> known = {"base_vertices", "levels", "iterations", "passes", "relax_rounds",
                                              "coverage_rounds", "repair_rounds", "angle_rounds", "normalize",
                                              "min_angle_deg", "max_hd_relative", "max_rms_relative", "max_flipped",
                                              "budget_s", "allow_missed", "strict"};
  for (const auto& [k, v] : rj.items())
    if (!known.count(k)) throw InvalidParameter(where + ": unknown remesh field \"" + k + "\"");
  for (const char* b : {"normalize", "allow_missed", "strict"})
    if (rj.contains(b) && !rj[b].is_boolean()) throw InvalidParameter(where + ": remesh." + b + " must be true or false");
  RemeshOptions ro;
  const bool is_auto = rj.contains("base_vertices") && rj["base_vertices"].is_string();
  if (is_auto && rj["base_vertices"].get<std::string>() != "auto")
    throw InvalidParameter(where + ": remesh.base_vertices must be a whole number or \"auto\"");
  if (!is_auto) ro.base_vertices = remesh_int(rj, "base_vertices", ro.base_vertices, where);
  ro.levels = remesh_int(rj, "levels", ro.levels, where);
  ro.iterations = remesh_int(rj, "iterations", ro.iterations, where);
  ro.passes = remesh_int(rj, "passes", ro.passes, where);
  ro.relax_rounds = remesh_int(rj, "relax_rounds", ro.relax_rounds, where);
  ro.coverage_rounds = remesh_int(rj, "coverage_rounds", ro.coverage_rounds, where);
  ro.repair_rounds = remesh_int(rj, "repair_rounds", ro.repair_rounds, where);
  ro.angle_rounds = remesh_int(rj, "angle_rounds", ro.angle_rounds, where);
  ro.max_flipped = remesh_int(rj, "max_flipped", ro.max_flipped, where);
  AutoBase ab;
  try {
    ro.min_angle_deg = cli::json_number(rj, "min_angle_deg", ro.min_angle_deg);
    ro.max_hd = cli::json_number(rj, "max_hd_relative", ro.max_hd);
    ro.max_rms = cli::json_number(rj, "max_rms_relative", ro.max_rms);
    ab.budget_s = cli::json_number(rj, "budget_s", ab.budget_s);
  } catch (const InvalidParameter& e) {
    throw e.within(where, "remesh");
  }
  try {
    check_remesh_options(ro);
    if (!(ab.budget_s > 0)) throw InvalidParameter("budget_s must be a positive number of seconds");
  } catch (const ParameterError& e) {
    throw InvalidParameter(where + ": remesh: " + e.what());
  }
  if (automatic) *automatic = is_auto ? std::optional<AutoBase>(ab) : std::nullopt;
  return ro;
}

// A render of the job, its problems named by `where` ("JOB: renders[i]").
RenderSpec render_spec_at(const json& rj, const std::string& where) {
  try {
    return render_spec_from_json(rj);
  } catch (const InvalidParameter& e) {
    throw e.within(where);
  } catch (const json::exception& e) {
    throw InvalidParameter(where + ": " + e.what());
  }
}

// Replaces every array of more than kSummaryListMax entries in `j` by {"count", "list"}: "list" is its JSON
// pointer in `lists` (written to maps/lists.json), so the summary stays small (docs/batch.md).
constexpr size_t kSummaryListMax = 64;
void move_long_lists(json& j, const std::string& pointer, json& lists) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) move_long_lists(it.value(), pointer + "/" + it.key(), lists);
  } else if (j.is_array()) {
    if (j.size() > kSummaryListMax) {
      const size_t n = j.size();
      lists[pointer] = std::move(j);
      j = {{"count", n}, {"list", pointer}};
      return;
    }
    for (size_t i = 0; i < j.size(); ++i) move_long_lists(j[i], pointer + "/" + std::to_string(i), lists);
  }
}

// The job's watermark settings: "key", "params" and "embed".
Settings settings_from_json(const json& job, const std::string& job_path) {
  Settings s;
  if (job.contains("params")) {
    try {
      cli::params_from_json(job["params"], s.params, job_path);
    } catch (const InvalidParameter& e) {
      throw e.under("params");
    }
  }
  if (job.contains("key")) {
    if (!job["key"].is_string()) throw InvalidParameter(job_path + ": \"key\" must be a string");
    s.key = job["key"].get<std::string>();
  }
  const json e = job.value("embed", json::object());
  if (!e.is_object()) throw InvalidParameter(job_path + ": \"embed\" must be an object");
  for (const auto& [k, v] : e.items())
    if (k != "robust" && k != "hc_text" && k != "fragile") throw InvalidParameter(job_path + ": unknown embed field \"" + k + "\"");
  s.robust = e.contains("robust");
  if (s.robust) {
    if (!e["robust"].is_string()) throw InvalidParameter(job_path + ": embed.robust must be a hex string");
    s.robust_hex = e["robust"].get<std::string>();
    try {
      const Bits b = bits_from_hex(s.robust_hex);
      set_parameter(s.params, *find_parameter("robust_bits"), static_cast<double>(b.size()), job_path + ": embed.robust",
                    "the payload's length");
    } catch (const ParameterError& ex) {
      throw InvalidParameter(job_path + ": embed.robust: " + ex.what());
    }
  }
  s.high_capacity = e.contains("hc_text");
  if (s.high_capacity) {
    if (!e["hc_text"].is_string()) throw InvalidParameter(job_path + ": embed.hc_text must be a string");
    s.hc_text = e["hc_text"].get<std::string>();
  }
  if (e.contains("fragile") && !e["fragile"].is_boolean()) throw InvalidParameter(job_path + ": embed.fragile must be true or false");
  s.fragile = e.value("fragile", false);
  return s;
}

}  // namespace

void check_batch_job(const json& job, const std::string& job_path) {
  if (!job.is_object()) throw InvalidParameter(job_path + ": a job must be a JSON object");
  static const std::set<std::string> known = {"input", "output_dir", "key", "params", "embed", "attacks", "renders",
                                              "metrics", "msdm", "save_watermarked", "description", "remesh", "eval",
                                              "reference"};
  for (const auto& [k, v] : job.items())
    if (!known.count(k)) throw InvalidParameter(job_path + ": unknown job field \"" + k + "\"");
  if (!job.contains("input")) throw InvalidParameter(job_path + ": the job needs an \"input\" mesh");
  for (const char* f : {"input", "output_dir", "save_watermarked", "reference", "description"})
    if (job.contains(f) && !job[f].is_string()) throw InvalidParameter(job_path + ": \"" + f + "\" must be a string");
  for (const char* f : {"metrics", "msdm"})
    if (job.contains(f) && !job[f].is_boolean()) throw InvalidParameter(job_path + ": \"" + f + "\" must be true or false");
  const Settings s = settings_from_json(job, job_path);
  if (job.contains("remesh")) remesh_options_from_json(job["remesh"], job_path);
  std::set<std::string> versions = {"original"};
  if (s.robust || s.high_capacity || s.fragile) versions.insert("watermarked");
  if (job.contains("attacks")) {
    if (!job["attacks"].is_array()) throw InvalidParameter(job_path + ": \"attacks\" must be an array");
    int index = 0;
    for (const json& a : job["attacks"]) {
      const std::string where = job_path + ": attacks[" + std::to_string(index++) + "]";
      try {
        cli::attack_from_json(a, where);
      } catch (const InvalidParameter&) {
        throw;
      } catch (const ParameterError& e) {
        throw InvalidParameter(e.what());
      }
      if (a.contains("name") && !a["name"].is_string()) throw InvalidParameter(where + ": \"name\" must be a string");
      versions.insert(a.value("name", "attack" + std::to_string(index)));
    }
  }
  if (job.contains("eval")) {
    EvalOptions eo;
    eo.params = s.params;
    try {
      eval_options_from_json(job["eval"], eo, job_path + ": eval");
    } catch (const InvalidParameter&) {
      throw;
    } catch (const ParameterError& e) {
      throw InvalidParameter(e.what());
    }
  }
  if (job.contains("renders")) {
    if (!job["renders"].is_array()) throw InvalidParameter(job_path + ": \"renders\" must be an array");
    int index = 0;
    for (const json& rj : job["renders"]) {
      const std::string where = job_path + ": renders[" + std::to_string(index++) + "]";
      const RenderSpec spec = render_spec_at(rj, where);
      if (!versions.count(spec.version))
        throw InvalidParameter(where + ": no version \"" + spec.version + "\" (original, watermarked or an attack name)");
    }
  }
}

namespace {

// One batch job as it runs: the job, its folders and settings, the versions of the mesh made so far (each with
// its per-vertex maps, for the renders), and the summary being written.
class BatchRun {
 public:
  BatchRun(json job, const std::string& job_path, const std::string& out_override, bool quiet)
      : job_(std::move(job)), job_path_(job_path), quiet_(quiet), t0_(std::chrono::steady_clock::now()) {
    job_dir_ = fs::absolute(job_path).parent_path();
    input_ = job_["input"].get<std::string>();
    if (input_.is_relative()) input_ = job_dir_ / input_;
    out_dir_ = out_override.empty() ? fs::path(job_.value("output_dir", "out/batch")) : fs::path(out_override);
    fs::create_directories(out_dir_);
    s_ = settings_from_json(job_, job_path_);
    summary_["job"] = job_path_;
    summary_["input"] = input_.string();
    // A job that embeds nothing, given a "reference", reads its input as a suspect of any connectivity.
    embed_ = s_.robust || s_.high_capacity || s_.fragile;
  }

  // "reference": the owner's semiregular mesh for the informed extraction (docs/informed.md); then the input,
  // remeshed when the job asks.
  void load() {
    if (job_.contains("reference")) {
      if (!job_["reference"].is_string()) throw ParameterError(job_path_ + ": \"reference\" must be a mesh file name");
      fs::path rp = job_["reference"].get<std::string>();
      if (rp.is_relative()) rp = job_dir_ / rp;
      log(quiet_, "loading the reference " + rp.string());
      ReadOptions ro;
      ro.primitive_filter = has_semiregular_levels;
      reference_file_ = read_mesh(rp.string(), ro);
      summary_["reference"] = rp.string();
    }
    log(quiet_, "loading " + input_.string());
    if (reference_file_ && !embed_) {
      ReadOptions soup;
      soup.validate = false;  // a suspect may be non-manifold
      soup.primitive_filter = has_semiregular_levels;
      loaded_.path = input_.string();
      loaded_.mesh = read_mesh(input_.string(), soup);
      validate_soup(loaded_.mesh, input_.string());
      loaded_.stats.reason = "read as a suspect for the informed extraction";
    } else {
      loaded_ = load_mesh_file(input_.string(), s_.params);
    }
    if (job_.contains("remesh")) remesh_input();
    summary_["vertices"] = loaded_.mesh.num_vertices();
    summary_["levels"] = loaded_.stats.levels;
    summary_["semiregular"] = loaded_.semiregular;
    if (!loaded_.semiregular) summary_["reason"] = loaded_.stats.reason;
    try {
      perceptual_ = job_.value("msdm", false);
    } catch (const json::exception&) {
      throw ParameterError(job_path_ + ": \"msdm\" must be true or false");
    }
    versions_["original"].mesh = loaded_.mesh;
    if (!loaded_.texture.empty()) versions_["original"].fields["texture"] = loaded_.texture;
  }

  // The suspect read against the reference, or the input marked, saved if asked, read back and measured.
  void embed_and_check() {
    if (reference_file_ && !embed_) {
      log(quiet_, "informed extraction against the reference");
      summary_["informed"] = read_marks_informed(loaded_.mesh, *reference_file_, s_).json;
    }
    if (!embed_) return;
    if (!loaded_.semiregular) throw NotSemiregularError(input_.string() + ": not semiregular: " + loaded_.stats.reason);
    log(quiet_, "embedding");
    const Embedded em = embed_mesh(loaded_.mesh, s_);
    Version& w = versions_["watermarked"];
    w.mesh = em.mesh;
    w.fields = displacement_maps(em.report);
    if (!loaded_.texture.empty()) w.fields["texture"] = loaded_.texture;  // the same vertices
    versions_["original"].fields = w.fields;
    summary_["embed"] = embed_summary(em.report, em.ms);
    if (job_.contains("save_watermarked")) save_watermarked(em.mesh);
    const MarksRead c = read_marks(em.mesh, s_);
    w.fields["authentication"] = c.invalid;
    summary_["watermarked"] = c.json;
    if (job_.value("metrics", true)) {
      const Distortion d = measure_distortion(loaded_.mesh, em.mesh, perceptual_);
      summary_["watermarked"]["metrics"] = distortion_json(d);
      if (!d.msdm_local.empty()) w.fields["msdm"] = d.msdm_local;
    }
  }

  // Every attack of the job on the watermarked mesh (or the input), measured and read back.
  void attack() {
    const Mesh& reference = marked_or_input();
    json attacks = json::array();
    int index = 0;
    for (const json& a : job_.value("attacks", json::array())) {
      const std::string where = job_path_ + ": attacks[" + std::to_string(index++) + "]";
      const AttackOptions opt = cli::attack_from_json(a, where);
      const std::string name = a.value("name", "attack" + std::to_string(index));
      log(quiet_, "attack " + name + ": " + opt.describe());
      attacks.push_back(attack_entry(reference, opt, name));
    }
    summary_["attacks"] = attacks;
  }

  // "eval": the evaluation harness as a job kind, its tables and ROC into output_dir/eval.
  void evaluate_job() {
    if (!job_.contains("eval")) return;
    EvalOptions eo;
    eo.params = s_.params;
    eo.key = s_.key;
    if (s_.robust) eo.robust = bits_from_hex(s_.robust_hex);
    eo.hc_text = s_.high_capacity ? s_.hc_text : "";
    eval_options_from_json(job_["eval"], eo, job_path_ + ": eval");
    if (!is_paper_mode(eo.params.robust)) eo.compare = paper_robust_mode(eo.params.robust);
    log(quiet_, "evaluating (attack grid and ROC)");
    const EvalResult er = evaluate(loaded_.mesh, eo);
    const fs::path dir = out_dir_ / "eval";
    write_eval_report(er, eo, input_.filename().string(), dir.string());
    summary_["eval"] = {{"dir", dir.string()}, {"embed_ms", er.embed_ms}, {"mrms_1e3", er.mrms}, {"rows", er.rows.size()}};
  }

  // Every render of the job through OSMesa.
  void render() {
    json renders = json::array();
    if (job_.contains("renders") && !job_["renders"].empty()) {
      log(quiet_, "rendering through OSMesa");
      engine::OsmesaContext gl;
      summary_["gl"] = engine::gl_description();
      engine::MeshRenderer renderer;
      std::string uploaded;
      int index = 0;
      for (const json& rj : job_["renders"]) {
        const std::string where = job_path_ + ": renders[" + std::to_string(index++) + "]";
        renders.push_back(render_one(renderer, render_spec_at(rj, where), where, uploaded));
      }
    }
    summary_["renders"] = renders;
  }

  // The summary, with long lists (the ids of thousands of invalid vertices) beside it, which keeps their count.
  void write_summary() {
    summary_["time_ms"] = ms_since(t0_);
    json lists = json::object();
    move_long_lists(summary_, "", lists);
    if (!lists.empty()) {
      const fs::path lists_path = out_dir_ / "maps" / "lists.json";
      fs::create_directories(lists_path.parent_path());
      write_file_atomically(lists_path.string(), lists.dump() + "\n");
      summary_["lists_file"] = "maps/lists.json";
    }
    const fs::path summary_path = out_dir_ / "summary.json";
    write_file_atomically(summary_path.string(), summary_.dump(2) + "\n");
    log(quiet_, "summary in " + summary_path.string());
  }

 private:
  const Mesh& marked_or_input() { return versions_.count("watermarked") ? versions_["watermarked"].mesh : loaded_.mesh; }

  void remesh_input() {
    const json& rj = job_["remesh"];
    std::optional<AutoBase> automatic;
    const RemeshOptions ro = remesh_options_from_json(rj, job_path_, &automatic);
    log(quiet_, "remeshing to " + (automatic ? std::string("the base size that meets the targets (auto)")
                                              : std::to_string(ro.base_vertices) + " base vertices") +
                    " and J = " + std::to_string(ro.levels));
    RemeshReport rr;
    loaded_ = remesh_mesh(loaded_.mesh, loaded_.path, ro, rj.value("normalize", true), s_.params, rr, null_progress(),
                          automatic ? &*automatic : nullptr);
    summary_["remesh"] = report::remesh_json(rr, ro);
    summary_["remesh"]["analysed_levels"] = loaded_.stats.levels;
    summary_["remesh"]["auto"] = automatic.has_value();
    if (rr.targets_met()) return;
    std::string missed;
    for (const std::string& m : rr.missed) missed += (missed.empty() ? "" : ", ") + m;
    // As hwm remesh: the job goes on with the best state reached, after a warning; "strict": true (or
    // "allow_missed": false) fails it.
    if (rj.value("strict", false) || !rj.value("allow_missed", true))
      throw Error(input_.string() + ": the remesh at " + std::to_string(rr.base_vertices) + " base vertices misses " + missed +
                  " (\"base_vertices\": \"auto\" searches a size that meets them; without \"strict\" the job goes on)");
    log(quiet_, "warning: the remesh misses " + missed + "; the job goes on with the best state reached (\"strict\": true fails it)");
  }

  void save_watermarked(const Mesh& marked) {
    const fs::path p = out_dir_ / job_["save_watermarked"].get<std::string>();
    if (same_file(p.string(), input_.string()))
      throw Error(job_path_ + ": save_watermarked " + p.string() + " is the input mesh; refusing to overwrite it");
    WriteOptions wo;
    wo.precision = s_.params.precision;
    std::vector<std::string> notes;
    save_version(loaded_, marked, p.string(), wo, &notes);
    summary_["watermarked_file"] = p.string();
    summary_["watermarked_file_notes"] = notes;
  }

  // One attack: its mesh as a version, its distortion measured in the input's pose (a random similarity's
  // distances would measure the pose, not the attack), the marks read back, and an attack that changed the
  // connectivity also read informed (against the job's reference, else the watermarked mesh the job made).
  json attack_entry(const Mesh& reference, const AttackOptions& opt, const std::string& name) {
    const AttackResult r = apply_attacks(reference, opt);
    json entry = {{"name", name}, {"attack", cli::attack_to_json(opt)}, {"vertices", r.mesh.num_vertices()}};
    Version& v = versions_[name];
    v.mesh = r.mesh;
    if (job_.value("metrics", true)) {
      const Distortion d = measure_distortion(reference, aligned_to_input(r), perceptual_);
      entry["metrics"] = distortion_json(d);
      if (r.similarity) entry["metrics"]["similarity_undone"] = true;
      v.fields["distance"] = to_floats(d.distance.field_b);
      if (!d.msdm_local.empty()) v.fields["msdm"] = d.msdm_local;
    }
    if (embed_) {
      try {
        const MarksRead c = read_marks(r.mesh, s_);
        entry["extraction"] = c.json;
        v.fields["authentication"] = c.invalid;
        if (!r.region.empty()) {
          const Localisation l = localisation(r.region, c.invalid);
          entry["localisation"] = {{"region_vertices", l.region}, {"flagged", l.flagged}, {"tpr", l.tpr}, {"fpr", l.fpr}};
        }
      } catch (const NotSemiregularError& e) {
        entry["extraction"] = {{"error", e.what()}};
      }
    }
    if (r.connectivity_changed && (reference_file_ || embed_) && s_.robust) {
      log(quiet_, "informed extraction of " + name);
      entry["informed"] = read_marks_informed(r.mesh, reference_file_ ? *reference_file_ : reference, s_).json;
    }
    return entry;
  }

  // One render: the version's mesh uploaded (once for consecutive renders of it), its map, the camera.
  json render_one(engine::MeshRenderer& renderer, RenderSpec spec, const std::string& where, std::string& uploaded) {
    auto it = versions_.find(spec.version);
    if (it == versions_.end())
      throw ParameterError(where + ": no version \"" + spec.version + "\" (original, watermarked or an attack name)");
    if (uploaded != spec.version) {
      upload_mesh(renderer, it->second.mesh);
      uploaded = spec.version;
    }
    if (spec.map != "none") {
      auto f = it->second.fields.find(spec.map);
      if (f == it->second.fields.end())
        throw ParameterError(where + ": the map \"" + spec.map + "\" is not available for \"" + spec.version + "\"" +
                             (spec.map == "msdm" ? std::string(" (it needs \"msdm\": true in the job)") : std::string()));
      if (is_color_map(spec.map)) {
        renderer.clear_scalars();
        renderer.set_colors(f->second);
      } else {
        renderer.clear_colors();
        renderer.set_scalars(f->second);
        spec.style.range = spec.map == "authentication" ? engine::kAuthRange : spec.range.resolve(f->second);
      }
    } else {
      renderer.clear_scalars();
      renderer.clear_colors();
    }
    engine::Camera cam;
    try {
      cam = spec_camera(renderer, spec);
    } catch (const std::invalid_argument& e) {  // engine/'s error: a saved camera it cannot take
      throw ParameterError(where + ": " + e.what());
    }
    const engine::Image img = renderer.render_offscreen(cam, spec.style, spec.width, spec.height, spec.transparent);
    const fs::path file = out_dir_ / spec.file;
    engine::write_png(img, file.string());
    log(quiet_, "wrote " + file.string());
    return {{"file", file.string()}, {"version", spec.version}, {"map", spec.map}, {"range", spec.style.range},
            {"camera", cam.to_json()}};
  }

  json job_;
  std::string job_path_;
  bool quiet_ = false;
  std::chrono::steady_clock::time_point t0_;
  fs::path job_dir_, input_, out_dir_;
  Settings s_;
  bool embed_ = false;
  bool perceptual_ = false;  // "msdm": MSDM and MSDM2 in every metrics object, and the "msdm" map
  json summary_;
  std::optional<Mesh> reference_file_;
  LoadedMesh loaded_;
  std::map<std::string, Version> versions_;
};

// The job file, parsed and checked: everything that can be checked without the mesh is checked before anything
// is read or written.
json read_job(const std::string& job_path) {
  json job;
  try {
    job = json::parse(read_file(job_path));
  } catch (const json::exception& e) {
    throw InvalidParameter(job_path + ": not a valid JSON job (" + e.what() + ")");
  }
  try {
    check_batch_job(job, job_path);
  } catch (const json::exception& e) {
    throw InvalidParameter(job_path + ": " + e.what());
  }
  return job;
}

}  // namespace

int run_batch(const std::string& job_path, const std::string& out_override, bool quiet) {
  BatchRun run(read_job(job_path), job_path, out_override, quiet);
  run.load();
  run.embed_and_check();
  run.attack();
  run.evaluate_job();
  run.render();
  run.write_summary();
  return 0;
}

}  // namespace hwm::app
