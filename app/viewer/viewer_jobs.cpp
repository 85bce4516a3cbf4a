// The viewer's work on the job thread (open, embed, attack, extract, informed extraction, remesh) and what
// it saves: meshes, parameters files shared with the CLI, and the equivalent CLI commands.
#include "viewer/viewer_impl.h"

namespace hwm::app {

void Viewer::open(const std::string& path) {
  const WatermarkParams params = params_for_next_mesh();
  const bool started = runner_.start("load " + path, [this, path, params](Progress& p) -> JobRunner::Commit {
    auto loaded = std::make_shared<LoadedMesh>(load_mesh_file(path, params, p));
    return [this, loaded] {
      loaded_ = loaded;
      remesh_report_.reset(), remesh_input_.reset();
      for (Version& v : versions_) v = Version{};
      clear_attack_history();
      clear_undo();
      // The previous mesh's embedding figures, distortions and copied commands are not this one's.
      report_.reset(), embed_distortion_.reset(), attack_distortion_.reset();
      copied_at_ = {};
      side_by_side_ = false;
      informed_.reset();
      versions_[kOriginal].mesh = loaded->mesh;
      add_texture(versions_[kOriginal]);
      versions_[kOriginal].description = fs::path(loaded->path).filename().string();
      // A fresh number from the viewer's counter: the reset above put every version's back to 0, so a
      // per-version increment gave the new mesh the previous one's number and it was never uploaded.
      versions_[kOriginal].generation = ++generation_;
      // The local attack's region belongs to the previous mesh (its vertex ids mean nothing here).
      attack_.region = Region{};
      fields_.reset();
      attack_fields_.reset();
      left_version_ = kOriginal;
      right_version_ = kOriginal;
      map_ = "none";
      fit_pending_ = true;
      recent_.add(loaded->path);
      window_.set_title("hwm - " + loaded->path);
      log("loaded " + loaded->path + (loaded->semiregular ? "" : " (not semiregular: " + loaded->stats.reason + ")"));
      if (!loaded->texture.empty())
        log("  the texture map shows the file's base colour at each vertex (map: texture)");
      else if (loaded->asset && loaded->asset->capture.gltf)
        log("  no texture map: " + loaded->texture_note);
      if (!loaded->semiregular) show_remesh_hint_ = true;
      choose_levels();
    };
  });
  if (!started) log_error("a job is running; wait or cancel it before opening " + path);
}

WatermarkParams Viewer::params_for_next_mesh() const {
  WatermarkParams p = settings_.params;
  if (levels_auto_) p.max_levels = -1;
  return p;
}

void Viewer::choose_levels() {
  WatermarkParams& w = settings_.params;
  if (levels_auto_) w.max_levels = -1;  // chosen for the previous mesh: choose again
  levels_auto_ = false;
  if (!loaded_ || !loaded_->semiregular || !loaded_->hierarchy || w.max_levels >= 0) return;
  if (!settings_.robust && !settings_.high_capacity) return;
  EmbedRequest req;
  try {
    req = settings_.request();
  } catch (const ParameterError&) {
    return;  // a payload being typed: the field says what is wrong
  }
  // The rule hwm embed follows (automatic_levels), so the viewer's J is the command line's.
  const int J = automatic_levels(*loaded_->hierarchy, req, w), deepest = loaded_->hierarchy->num_levels();
  if (J < deepest) {
    w.max_levels = J;
    levels_auto_ = true;
    log("max levels set to " + std::to_string(J) + " of " + std::to_string(deepest) +
        ": the coarsest level with room for the payloads (as hwm embed chooses it)");
  }
}

void Viewer::embed() {
  if (!loaded_ || !loaded_->semiregular) return log_error("load a semiregular mesh first");
  if (!fields_.errors().empty())
    return log_error("not embedded: " + fields_.errors().begin()->second + " (the field holds a refused value)");
  if (const std::string p = robust_payload_problem(); !p.empty()) return log_error("not embedded: " + p);
  const Settings s = settings_;
  const Mesh original = loaded_->mesh;
  const bool perceptual = perceptual_;
  runner_.start("embed", [this, s, original, perceptual](Progress& p) -> JobRunner::Commit {
    p.phase("embedding");
    auto e = std::make_shared<Embedded>(embed_mesh(original, s, p));
    p.phase("extracting");
    auto c = std::make_shared<MarksRead>(read_marks(e->mesh, s, p));
    p.phase("measuring");
    auto d = std::make_shared<Distortion>(measure_distortion(original, e->mesh, perceptual, p));
    return [this, e, c, d] {
      Version& w = versions_[kWatermarked];
      w = Version{};
      w.mesh = e->mesh;
      w.fields = displacement_maps(e->report);
      w.fields["authentication"] = c->invalid;
      if (!d->msdm_local.empty()) w.fields["msdm"] = d->msdm_local;
      w.check = *c;
      w.description = "watermarked";
      w.generation = ++generation_;
      versions_[kOriginal].fields = w.fields;
      versions_[kOriginal].fields.erase("authentication");
      versions_[kOriginal].fields.erase("msdm");
      add_texture(w);
      add_texture(versions_[kOriginal]);
      versions_[kAttacked] = Version{};
      clear_attack_history();  // they attacked the previous watermarked mesh
      attack_distortion_.reset();
      embed_distortion_ = *d;
      report_ = e->report;
      embed_ms_ = e->ms;
      left_version_ = kWatermarked;
      if (map_ == "none") map_ = "total";
      log("embedded in " + std::to_string(static_cast<int>(e->ms)) + " ms; max displacement " +
          std::to_string(e->report.total_displacement.max) + "; " + distortion_text(*d));
      for (const std::string& note : embed_notes(e->report)) log("note: " + note);
      for (const std::string& warning : embed_warnings(e->report)) log("warning: " + warning);
    };
  });
}

void Viewer::add_texture(Version& v) const {
  if (loaded_ && !loaded_->texture.empty() && v.mesh && same_connectivity(*v.mesh)) v.fields["texture"] = loaded_->texture;
}

void Viewer::attack() {
  const int src = versions_[kWatermarked].mesh ? kWatermarked : kOriginal;
  if (!versions_[src].mesh) return log_error("load a mesh first");
  if (!attack_fields_.errors().empty())
    return log_error("not attacked: " + attack_fields_.errors().begin()->second + " (the field holds a refused value)");
  const Mesh mesh = *versions_[src].mesh;
  const AttackOptions a = attack_;
  const Settings s = settings_;
  const bool marked = versions_[kWatermarked].mesh.has_value();
  const bool perceptual = perceptual_;
  runner_.start("attack", [this, mesh, a, s, marked, perceptual](Progress& p) -> JobRunner::Commit {
    p.phase("attacking");
    auto r = std::make_shared<AttackResult>(apply_attacks(mesh, a, p));
    p.phase("measuring");
    auto d = std::make_shared<Distortion>(measure_distortion(mesh, r->mesh, perceptual, p));
    p.phase("extracting");
    std::shared_ptr<MarksRead> c;
    std::string lost;
    if (marked) {
      // The attacked mesh is shown whatever its reading: a mesh the marks cannot be read from (no longer
      // semiregular, or the fragile steps cannot be derived from its geometry) says why, and loses nothing.
      try {
        c = std::make_shared<MarksRead>(read_marks(r->mesh, s, p));
      } catch (const Cancelled&) {
        throw;
      } catch (const Error& e) {
        lost = std::string("not extracted from the attacked mesh: ") + e.what();
      }
    }
    return [this, r, d, c, a, lost] {
      Version& v = versions_[kAttacked];
      v = Version{};
      v.mesh = r->mesh;
      v.region = r->region;
      v.fields["distance"] = to_floats(d->distance.field_b);
      if (!d->msdm_local.empty()) v.fields["msdm"] = d->msdm_local;
      if (c) {
        v.fields["authentication"] = c->invalid;
        v.check = *c;
      }
      v.description = a.describe();
      add_texture(v);  // an attack that only moves points keeps the texture's vertices
      v.generation = ++generation_;
      attack_distortion_ = *d;
      record_attack();
      left_version_ = kAttacked;
      // A map the attacked mesh has (the displacement maps are the watermarked mesh's): its authentication,
      // or its distance to what it attacked; not a grey mesh with no legend.
      if (map_ != "none" && !v.fields.count(map_)) map_ = v.fields.count("authentication") ? "authentication" : "distance";
      log("attacked: " + a.describe() + "; " + distortion_text(*d));
      if (!lost.empty()) log_error(lost);
    };
  });
}

void Viewer::extract_job(int version) {
  if (!versions_[version].mesh) return log_error(std::string("no ") + kVersionNames[version] + " mesh to check");
  const Mesh mesh = *versions_[version].mesh;
  Settings s = settings_;
  // A J the viewer chose is not necessarily the one a file was marked at: read it at every J, as hwm extract.
  if (levels_auto_) s.params.max_levels = -1;
  runner_.start("extract", [this, mesh, s, version](Progress& p) -> JobRunner::Commit {
    p.phase("extracting");
    auto c = std::make_shared<MarksRead>(read_marks(mesh, s, p));
    return [this, c, version] {
      versions_[version].check = *c;
      versions_[version].fields["authentication"] = c->invalid;
      ++versions_[version].generation;
      if (version == kAttacked && history_shown_ >= 0) history_[history_shown_].version = versions_[kAttacked];
      log(std::string("extracted from the ") + kVersionNames[version] + " mesh: " +
          std::to_string(c->extraction.fragile.invalid_vertices) + " invalid vertices");
    };
  });
}

void Viewer::extract_informed_job(int version) {
  if (!versions_[version].mesh) return log_error(std::string("no ") + kVersionNames[version] + " mesh to read");
  if (reference_path_.empty() && !versions_[kWatermarked].mesh)
    return log_error("name a reference file (the owner's semiregular mesh) or embed first");
  const Mesh suspect = *versions_[version].mesh;
  const std::optional<Mesh> in_memory = versions_[kWatermarked].mesh;
  const std::string path = reference_path_;
  const Settings s = settings_;
  runner_.start("extract with reference", [this, suspect, in_memory, path, s](Progress& p) -> JobRunner::Commit {
    ReadOptions ro;
    ro.primitive_filter = has_semiregular_levels;
    auto reference = std::make_shared<Mesh>(path.empty() ? *in_memory : read_mesh(path, ro));
    auto c = std::make_shared<InformedMarksRead>(read_marks_informed(suspect, *reference, s, p));
    return [this, c, reference, path] {
      informed_ = *c;
      const InformedExtraction& x = c->extraction;
      if (!x.matched) return log_error(x.mismatch);
      Version& r = versions_[kReference];
      r = Version{};
      r.mesh = *reference;
      r.fields["informed_distance"] = c->distance;
      r.fields["erased"] = c->erased;
      r.description = path.empty() ? "watermarked (reference)" : fs::path(path).filename().string();
      r.generation = ++generation_;
      Version& a = versions_[kAligned];
      a = Version{};
      a.mesh = c->aligned;
      a.description = "suspect aligned to the reference";
      a.generation = ++generation_;
      left_version_ = kReference;
      right_version_ = kAligned;
      side_by_side_ = true;
      map_ = "informed_distance";
      fit_pending_ = true;  // the reference's frame, not the suspect's
      log("informed extraction: " + (x.robust ? std::string(x.robust->intact ? "intact" : "not intact") : x.robust_error) +
          ", RMS residual " + std::to_string(100 * x.registration.rms_residual) + "% of the diagonal, " +
          std::to_string(x.resampling.erased_count) + " vertices erased");
    };
  });
}

void Viewer::remesh_job() {
  if (!loaded_) return;
  // A remeshed mesh shown with its report is remeshed again from the same input.
  const std::shared_ptr<const LoadedMesh> source = remesh_report_ && remesh_input_ ? remesh_input_ : loaded_;
  const RemeshOptions o = remesh_;
  const bool normalize = remesh_normalize_;
  const std::optional<AutoBase> automatic = remesh_auto_ ? std::optional<AutoBase>(remesh_search_) : std::nullopt;
  const WatermarkParams params = params_for_next_mesh();
  runner_.start("remesh", [this, source, o, normalize, automatic, params](Progress& p) -> JobRunner::Commit {
    auto report = std::make_shared<RemeshReport>();
    auto loaded = std::make_shared<LoadedMesh>(remesh_mesh(source->mesh, source->path + " (remeshed)", o, normalize, params,
                                                           *report, p, automatic ? &*automatic : nullptr));
    return [this, loaded, report, source] {
      loaded_ = loaded;
      remesh_report_ = report;
      remesh_input_ = source;
      for (Version& v : versions_) v = Version{};
      clear_attack_history();
      clear_undo();
      informed_.reset();
      versions_[kOriginal].mesh = loaded->mesh;
      versions_[kOriginal].generation = ++generation_;
      left_version_ = right_version_ = kOriginal;
      map_ = "none";
      fit_pending_ = true;
      char b[320];
      std::snprintf(b, sizeof b, "remeshed: %d base vertices%s, J = %d, %d vertices; HD %.3g%%, RMS %.3g%% of the diagonal, %d flipped, min angle %.3g deg",
                    report->base_vertices, report->tried.empty() ? "" : " (auto)", loaded->stats.levels, report->vertices,
                    report->hd_relative * 100, report->rms_relative * 100, report->flipped, report->min_angle_deg);
      log(b);
      if (!report->targets_met()) {
        std::string m;
        for (const std::string& x : report->missed) m += (m.empty() ? "" : ", ") + x;
        log("warning: the remesh misses " + m + " (the Info panel's report; the auto base size searches one that meets them)");
      }
      choose_levels();
    };
  });
}

void Viewer::save(int version, const std::string& path, bool overwrite) {
  try {
    if (!versions_[version].mesh) throw Error("nothing to save");
    if (loaded_ && same_file(path, loaded_->path)) throw Error(path + ": refusing to overwrite the input file");
    if (!overwrite && fs::exists(path)) {
      if (script_active()) throw Error(path + " exists; the script's save needs \"overwrite\": true to replace it");
      overwrite_version_ = version;
      overwrite_path_ = path;
      return;
    }
    WriteOptions wo;
    wo.precision = settings_.params.precision;
    std::vector<std::string> notes;
    if (loaded_) save_version(*loaded_, *versions_[version].mesh, path, wo, &notes);
    else write_mesh(*versions_[version].mesh, path, wo);
    if (version == kWatermarked) last_watermarked_file_ = path;
    log(std::string("saved the ") + kVersionNames[version] + " mesh to " + path);
    for (const std::string& n : notes) log("  " + n);
  } catch (const std::exception& e) {
    log_error(e.what());
  }
}

void Viewer::save_params(const std::string& path) {
  try {
    const json j = cli::saved_params_json(settings_.params, report_ ? &report_->fragile_steps : nullptr);
    write_file_atomically(path, j.dump(2) + "\n");
    log("saved the parameters to " + path + " (no key)");
  } catch (const std::exception& e) {
    log_error(e.what());
  }
}

void Viewer::load_params(const std::string& path) {
  try {
    WatermarkParams next;  // a file holds a whole set: what it does not name is the default
    cli::params_from_file(path, next);
    settings_.params = next;
    fields_.reset();
    levels_auto_ = next.max_levels < 0;
    if (levels_auto_) choose_levels();
    log("loaded the parameters of " + path);
  } catch (const std::exception& e) {
    log_error(e.what());
  }
}

void Viewer::reset_params() {
  settings_.params = WatermarkParams{};
  fields_.reset();
  levels_auto_ = true;
  choose_levels();
  log("parameters reset to their defaults");
}

std::string Viewer::quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string Viewer::cli_parameter_options() const {
  std::string o;
  const WatermarkParams defaults;
  for (const ParamSpec& p : parameter_table()) {
    if (p.flag.empty() || parameter_text(settings_.params, p) == parameter_text(defaults, p)) continue;
    if (p.type == ParamSpec::Type::kBool) {
      if (p.key == "soft") o += settings_.params.robust.soft ? " --soft-decoding" : " --hard-decoding";
      continue;
    }
    o += " --" + p.flag + " " + parameter_text(settings_.params, p);
  }
  // The J in force, always: the robust mark's level must be the one the embedding used.
  if (settings_.params.max_levels < 0 && loaded_ && loaded_->semiregular)
    o += " --max-levels " + std::to_string(loaded_->stats.levels);
  return o;
}

// The commands name this executable by its absolute path (so they run as pasted, installed or not) and a
// new output file, which neither the input nor a file the viewer saved is: beside the last saved watermarked
// file ("w_cli.off", to compare byte for byte), or beside the input, numbered past existing files.
std::pair<std::string, std::string> Viewer::cli_commands() const {
  const std::string in = loaded_ ? loaded_->path : "IN.off";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const std::string hwm = ec || exe.empty() ? "hwm" : quoted(exe.string());
  const fs::path out = last_watermarked_file_.empty() ? unused_name_beside(in, "watermarked")
                                                      : unused_name_beside(last_watermarked_file_, "cli");
  std::string embed = hwm + " embed " + quoted(in) + " " + quoted(out.string()) + " --key " + quoted(settings_.key);
  if (settings_.robust) embed += " --robust " + settings_.robust_hex;
  if (settings_.high_capacity) embed += " --hc-text " + quoted(settings_.hc_text);
  if (settings_.fragile) embed += " --fragile";
  const std::string options = cli_parameter_options();
  std::string extract = hwm + " extract " + quoted(out.string()) + " --key " + quoted(settings_.key);
  // hwm extract reads the robust frame by itself; the paper's scheme has no frame, so its length is given.
  if (settings_.robust && is_paper_mode(settings_.params.robust))
    extract += " --robust-bits " + std::to_string(4 * settings_.robust_hex.size());
  return {embed + options, extract + options};
}

void Viewer::copy_cli_commands() {
  const auto [embed, extract] = cli_commands();
  ImGui::SetClipboardText((embed + "\n" + extract + "\n").c_str());
  copied_commands_ = {{"embed", embed}, {"extract", extract}};
  copied_at_ = std::chrono::steady_clock::now();
  log("copied to the clipboard:\n" + embed + "\n" + extract);
}

}  // namespace hwm::app
