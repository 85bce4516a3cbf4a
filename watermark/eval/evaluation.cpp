#include "eval/evaluation.h"

#include "informed/informed.h"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>

#include "core/error.h"
#include "core/stopwatch.h"
#include "core/mesh_stats.h"
#include "keys/keys.h"
#include "metrics/hausdorff.h"
#include "metrics/msdm.h"

namespace hwm {

namespace {

GridLevel level(const std::string& family, const std::string& label, AttackOptions a, int seeds = 1,
                double paper = NAN) {
  return {family, label, a, seeds, paper, ""};
}

// The paper's Rabbit (Tables IV, V, VI).
double paper_rabbit(const std::string& family, double x) {
  if (family == "noise") return x == 0.0005 ? 0.92 : x == 0.0025 ? 0.59 : x == 0.005 ? 0.31 : NAN;
  if (family == "smoothing") return x == 10 ? 0.90 : x == 30 ? 0.71 : x == 50 ? 0.45 : NAN;
  if (family == "quantization") return x == 9 ? 0.84 : x == 8 ? 0.59 : x == 7 ? 0.05 : NAN;
  return NAN;
}


// `mesh` with the requested marks embedded under `params` (its report into `report` when given).
Mesh embed_copy(const Mesh& mesh, const EmbedRequest& req, const Keys& keys, const WatermarkParams& params,
                EmbedReport* report) {
  Hierarchy h = analyze_semiregular(mesh, "the mesh", 1, analysis_options(params));
  EmbedReport r = embed_watermarks(h, req, keys, params);
  if (report) *report = std::move(r);
  Mesh marked = mesh;
  marked.points = h.levels[0].points;
  return marked;
}

Extraction extract_unattacked(const Mesh& marked, const Keys& keys, const WatermarkParams& params, const Bits& robust) {
  return extract_watermarks(analyze(marked, analysis_options(params)), keys, params, static_cast<int>(robust.size()),
                            robust);
}

Bits random_bits(std::uint64_t seed, int n) {
  KeyedStream s(seed_key(seed), 7);
  Bits b(n);
  for (auto& x : b) x = static_cast<std::uint8_t>(s.bit());
  return b;
}

// Gaussian tail probabilities of Section VII-C.
double p_fp(double t, double m, double sd) { return 0.5 * std::erfc((t - m) / (sd * std::sqrt(2.0))); }
double p_fn(double t, double m, double sd) { return 0.5 * std::erfc((m - t) / (sd * std::sqrt(2.0))); }

// Gaussian fit of a population of correlations; the standard deviation is at least `floor`, the spread of
// the correlation's own resolution, so that a population with no spread (every run exact) still gets a
// finite, conservative tail instead of a step.
void fit(const std::vector<double>& v, double& mean, double& sd, double floor) {
  mean = 0;
  for (double x : v) mean += x;
  mean /= static_cast<double>(v.size());
  double s = 0;
  for (double x : v) s += (x - mean) * (x - mean);
  sd = std::max(std::sqrt(s / std::max<double>(1, static_cast<double>(v.size()) - 1)), floor);
}

}  // namespace

std::vector<GridLevel> connectivity_grid() {
  std::vector<GridLevel> g;
  auto add = [&](const std::string& label, auto f) {
    GridLevel l;
    l.family = "connectivity";
    l.label = label;
    f(l.attack);
    g.push_back(l);
  };
  for (double r : {0.5, 0.25, 0.1})
    add("simplify " + std::to_string(static_cast<int>(r * 100)) + "%", [r](AttackOptions& a) { a.simplify = r; });
  add("subdivide midpoint", [](AttackOptions& a) { a.subdivide = "midpoint"; });
  add("subdivide loop", [](AttackOptions& a) { a.subdivide = "loop"; });
  for (double c : {0.1, 0.3, 0.5})
    add("crop " + std::to_string(static_cast<int>(c * 100)) + "%", [c](AttackOptions& a) { a.crop = c; });
  add("simplify 50% + similarity + reordering, 7 digits", [](AttackOptions& a) {
    a.simplify = 0.5, a.similarity = a.reorder = true, a.precision = 7;
  });
  add("loop + similarity + reordering", [](AttackOptions& a) { a.subdivide = "loop", a.similarity = a.reorder = true; });
  add("simplify 50% + noise 0.1% + crop 30% + similarity + reordering, 7 digits", [](AttackOptions& a) {
    a.simplify = 0.5, a.noise = 0.001, a.crop = 0.3, a.similarity = a.reorder = true, a.precision = 7;
  });
  return g;
}

std::vector<GridLevel> default_grid(bool benchmark) {
  std::vector<GridLevel> g;
  AttackOptions a;
  a.reorder = true;
  g.push_back(level("content preserving", "vertex reordering", a));
  a = {};
  a.similarity = true;
  a.reorder = true;
  g.push_back(level("content preserving", "similarity + reordering", a));
  std::vector<double> noise = {0.0005, 0.0025, 0.005};
  if (benchmark) noise = {0.0005, 0.001, 0.0025, 0.003, 0.005};
  for (double n : noise) {
    a = {};
    a.noise = n;
    char b[32];
    std::snprintf(b, sizeof b, "%g%%", n * 100);
    g.push_back(level("noise", b, a, 5, paper_rabbit("noise", n)));
  }
  std::vector<int> smooth = {10, 30, 50};
  if (benchmark) smooth = {5, 10, 30, 50};
  for (int s : smooth) {
    a = {};
    a.smooth = s;
    g.push_back(level("smoothing", std::to_string(s) + " iterations", a, 1, paper_rabbit("smoothing", s)));
  }
  for (int q : {9, 8, 7}) {
    a = {};
    a.quantize = q;
    g.push_back(level("quantization", std::to_string(q) + " bits", a, 1, paper_rabbit("quantization", q)));
  }
  if (benchmark)
    for (int q : {11, 10, 9, 8, 7}) {
      a = {};
      a.quantize = q;
      a.quantize_mode = QuantizeMode::kBBox;
      g.push_back(level("quantization (bbox)", std::to_string(q) + " bits", a));
    }
  // The high-capacity family: the paper's claim (0.002% to 0.004% noise) and what asset pipelines do.
  for (double n : {0.00002, 0.00004, 0.00005, 0.0002, 0.0005}) {
    a = {};
    a.noise = n;
    char b[32];
    std::snprintf(b, sizeof b, "noise %g%%", n * 100);
    GridLevel l = level("high capacity", b, a, 3);
    l.paper_hc = n <= 0.00004 ? "yes" : "no";
    g.push_back(l);
  }
  for (int q : {16, 14, 12, 11}) {
    a = {};
    a.quantize = q;
    a.quantize_mode = QuantizeMode::kBBox;
    g.push_back(level("high capacity", "bbox quantization " + std::to_string(q) + " bits", a));
  }
  a = {};
  a.similarity = a.reorder = true;
  a.precision = 7;
  GridLevel l = level("high capacity", "similarity + reordering, 7 digits", a);
  l.paper_hc = "yes";
  g.push_back(l);
  return g;
}

namespace {

// The correlation of the robust payload read from `x`, 0 without a reading.
double robust_correlation(const Extraction& x) { return x.robust && x.robust->correlation ? *x.robust->correlation : 0; }

// The blind robust correlation of an attacked copy (`marked` under `a`) with the compared parameters, 0 when
// the structure is lost or nothing reads.
double blind_correlation(const Mesh& attacked, const Keys& keys, const WatermarkParams& params, const Bits& robust) {
  const Hierarchy h = analyze(attacked, analysis_options(params));
  if (h.num_levels() < 1) return 0;
  try {
    return *extract_robust(h, static_cast<int>(robust.size()), keys, params.robust, robust).correlation;
  } catch (const Error&) {
    return 0;
  }
}

// The default ROC attacks: noise at four strengths and smoothing at three (Section VII-C).
std::vector<GridLevel> default_roc_attacks() {
  std::vector<GridLevel> attacks;
  for (double n : {0.0005, 0.0015, 0.0025, 0.005}) {
    AttackOptions a;
    a.noise = n;
    char b[32];
    std::snprintf(b, sizeof b, "noise %g%%", n * 100);
    attacks.push_back(level("noise", b, a));
  }
  for (int s : {10, 30, 50}) {
    AttackOptions a;
    a.smooth = s;
    attacks.push_back(level("smoothing", "smoothing " + std::to_string(s), a));
  }
  return attacks;
}

// One attack's ROC from the right and wrong correlations: Gaussian fits (with the correlation's rounding
// spread as a floor), the curve, and the EER by bisection between the two means.
RocCurve roc_curve(const std::string& attack, std::vector<double> right, std::vector<double> wrong, double resolution) {
  RocCurve c;
  c.attack = attack;
  c.right = std::move(right);
  c.wrong = std::move(wrong);
  fit(c.right, c.mean_right, c.sd_right, resolution);
  fit(c.wrong, c.mean_wrong, c.sd_wrong, resolution);
  for (int t = 0; t <= 400; ++t) {
    const double th = -1 + t * 0.005;
    c.points.push_back({th, p_fp(th, c.mean_wrong, c.sd_wrong), p_fn(th, c.mean_right, c.sd_right)});
  }
  double lo = std::min(c.mean_wrong, c.mean_right), hi2 = std::max(c.mean_wrong, c.mean_right);
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi2);
    const double diff = p_fp(mid, c.mean_wrong, c.sd_wrong) - p_fn(mid, c.mean_right, c.sd_right);
    if ((diff > 0) == (c.mean_right >= c.mean_wrong)) lo = mid;
    else hi2 = mid;
  }
  c.eer_threshold = 0.5 * (lo + hi2);
  c.eer = p_fp(c.eer_threshold, c.mean_wrong, c.sd_wrong);
  return c;
}

// One run of hwm eval: the mesh in the unit sphere, marked once (and once with the compared configuration),
// then the attack grid, the connectivity attacks read informed, and the ROC.
class Evaluation {
 public:
  Evaluation(const Mesh& input, const EvalOptions& o, Progress& progress)
      : o_(o), progress_(progress), mesh_(input), keys_(Keys::from_passphrase(o.key)), cparams_(o.params) {
    normalize_to_unit_sphere(mesh_);
    if (o.threads > 0) limit_ = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, o.threads);
    res_.vertices = mesh_.num_vertices();
    dopt_.vertex_fields = false;
    dopt_.threads = 1;  // parallelism is across grid items
    dopt_.samples = o.samples;
    for (const GridLevel& g : o.grid) total_ += std::max(0, g.seeds);
    if (o.roc) total_ += o.roc_runs;
  }

  // Embedding (timed) and extraction without attack, the compared configuration's own embedding of the same
  // payloads, and the embedding's distortion.
  void mark() {
    req_.robust = o_.robust;
    if (!o_.hc_text.empty()) req_.high_capacity = std::vector<std::uint8_t>(o_.hc_text.begin(), o_.hc_text.end());
    req_.fragile = true;
    auto t0 = std::chrono::steady_clock::now();
    marked_ = embed_copy(mesh_, req_, keys_, o_.params, &res_.report);
    res_.embed_ms = ms_since(t0);
    res_.levels = res_.report.levels;
    t0 = std::chrono::steady_clock::now();
    const Extraction x0 = extract_unattacked(marked_, keys_, o_.params, o_.robust);
    res_.extract_ms = ms_since(t0);
    res_.correlation = robust_correlation(x0);
    res_.hc_intact = x0.high_capacity && x0.high_capacity->payload.intact;
    res_.fragile_invalid = x0.fragile.invalid_vertices;
    if (o_.compare) {
      cparams_.robust = *o_.compare;
      cparams_.hc.scheme = HighCapacityOptions::Scheme::kPaper;
      cmarked_ = embed_copy(mesh_, req_, keys_, cparams_, nullptr);
      const Extraction cx = extract_unattacked(cmarked_, keys_, cparams_, o_.robust);
      res_.compare_correlation = robust_correlation(cx);
      res_.compare_hc_intact = cx.high_capacity && cx.high_capacity->payload.intact;
    }
    const MeshDistance d0 = mesh_distance(mesh_, marked_, dopt_);
    res_.mrms = d0.mrms * 1e3;
    res_.hd = d0.hd * 1e3;
    res_.msdm = msdm(mesh_, marked_).msdm;
    if (o_.compare) {
      res_.compare_mrms = mesh_distance(mesh_, cmarked_, dopt_).mrms * 1e3;
      res_.compare_msdm = msdm(mesh_, cmarked_).msdm;
    }
  }

  // The grid: one task per (level, seed), all at once; then one row per level, the mean of its runs.
  void run_grid() {
    std::vector<Task> tasks;
    for (int l = 0; l < static_cast<int>(o_.grid.size()); ++l)
      for (int s = 1; s <= o_.grid[l].seeds; ++s) tasks.push_back({l, s});
    std::vector<Outcome> out(tasks.size());
    tbb::parallel_for(size_t{0}, tasks.size(), [&](size_t i) {
      if (progress_.stop_requested()) return;
      const GridLevel& g = o_.grid[tasks[i].level];
      out[i] = attacked(g.attack, tasks[i].seed);
      step(g.family + " " + g.label);
    });
    progress_.check();
    for (int l = 0; l < static_cast<int>(o_.grid.size()); ++l) res_.rows.push_back(grid_row(l, tasks, out));
  }

  // Connectivity attacks, read informed with the watermarked mesh as the reference. Sequential: the
  // registration runs Open3D's own threads.
  void read_connectivity_attacks() {
    if (o_.connectivity.empty()) return;
    const Hierarchy href = analyze(marked_, analysis_options(o_.params));
    for (const GridLevel& g : o_.connectivity) {
      progress_.check();
      res_.connectivity.push_back(connectivity_row(g, href));
      if (o_.on_step) o_.on_step(done_, total_, "informed " + g.label);
    }
  }

  // ROC (Section VII-C): per run a random payload and key, embedded alone; each attack then decoded with the
  // right key and payload and with a wrong key and another random payload.
  void run_roc() {
    if (!o_.roc || o_.roc_runs <= 0) return;
    const std::vector<GridLevel> attacks = o_.roc_attacks.empty() ? default_roc_attacks() : o_.roc_attacks;
    const int nr = o_.roc_runs, na = static_cast<int>(attacks.size());
    std::vector<double> right(static_cast<size_t>(nr) * na), wrong(right.size());
    tbb::parallel_for(0, nr, [&](int i) {
      if (progress_.stop_requested()) return;
      roc_run(i, attacks, &right[static_cast<size_t>(i) * na], &wrong[static_cast<size_t>(i) * na]);
      step("ROC run " + std::to_string(i + 1));
    });
    progress_.check();
    // The correlation of R bits moves in steps of 2 / R: its rounding spread is (2 / R) / sqrt(12).
    const double resolution = 2.0 / static_cast<double>(std::max<size_t>(1, o_.robust.size())) / std::sqrt(12.0);
    for (int a = 0; a < na; ++a) {
      std::vector<double> r, w;
      for (int i = 0; i < nr; ++i) {
        r.push_back(right[static_cast<size_t>(i) * na + a]);
        w.push_back(wrong[static_cast<size_t>(i) * na + a]);
      }
      res_.roc.push_back(roc_curve(attacks[a].label, std::move(r), std::move(w), resolution));
    }
  }

  EvalResult take() { return std::move(res_); }

 private:
  struct Task {
    int level, seed;
  };
  struct Outcome {
    double mrms = 0, hd = 0, msdm = -1, corr = 0, ber = 1, invalid = 1, ccorr = 0, cber = 1;
    bool hc = false, chc = false, lost = false;
  };

  void step(const std::string& what) {
    std::lock_guard lock(mu_);
    ++done_;
    progress_.update(static_cast<double>(done_) / total_);
    if (o_.on_step) o_.on_step(done_, total_, what);
  }

  // The marked mesh under `attack` with `seed`: its distortion (the similarity's pose undone: distances of the
  // attack itself) and every reading, the compared configuration's too.
  Outcome attacked(AttackOptions a, int seed) const {
    a.seed = static_cast<std::uint64_t>(seed);
    const AttackResult r = apply_attacks(marked_, a);
    Outcome oc;
    const Mesh aligned = aligned_to_input(r);
    const MeshDistance d = mesh_distance(marked_, aligned, dopt_);
    oc.mrms = d.mrms * 1e3;
    oc.hd = d.hd * 1e3;
    if (!r.connectivity_changed && r.mesh.faces == marked_.faces) oc.msdm = msdm(marked_, aligned).msdm;
    const Hierarchy ha = analyze(r.mesh, analysis_options(o_.params));
    if (ha.num_levels() < 1) {
      oc.lost = true;
      oc.corr = 0;
    } else {
      const Extraction x = extract_watermarks(ha, keys_, o_.params, static_cast<int>(o_.robust.size()), o_.robust);
      if (x.robust && x.robust->correlation) oc.corr = *x.robust->correlation, oc.ber = *x.robust->ber;
      oc.hc = x.high_capacity && x.high_capacity->payload.intact;
      oc.invalid = static_cast<double>(x.fragile.invalid_vertices) / std::max(1, r.mesh.num_vertices());
    }
    if (o_.compare) {
      const Hierarchy hb = analyze(apply_attacks(cmarked_, a).mesh, analysis_options(cparams_));
      if (hb.num_levels() >= 1) {
        try {
          const RobustExtraction xr = extract_robust(hb, static_cast<int>(o_.robust.size()), keys_, cparams_.robust, o_.robust);
          oc.ccorr = *xr.correlation, oc.cber = *xr.ber;
        } catch (const Error&) {
        }
        if (req_.high_capacity) try {
            oc.chc = extract_high_capacity(hb, keys_, cparams_.hc).payload.intact;
          } catch (const Error&) {
          }
      }
    }
    return oc;
  }

  EvalRow grid_row(int l, const std::vector<Task>& tasks, const std::vector<Outcome>& out) const {
    EvalRow row;
    row.family = o_.grid[l].family;
    row.label = o_.grid[l].label;
    row.description = o_.grid[l].attack.describe();
    row.paper_correlation = o_.grid[l].paper_correlation;
    row.paper_hc = o_.grid[l].paper_hc;
    double cc = 0, cb = 0, chc = 0, msdm_sum = 0;
    bool msdm_every_run = true;  // MSDM needs shared connectivity: -1 for the row unless every run has it
    for (size_t i = 0; i < tasks.size(); ++i) {
      if (tasks[i].level != l) continue;
      const Outcome& oc = out[i];
      ++row.runs;
      row.mrms += oc.mrms, row.hd += oc.hd, row.correlation += oc.corr, row.ber += oc.ber;
      msdm_sum += oc.msdm;
      msdm_every_run = msdm_every_run && oc.msdm >= 0;
      row.hc_intact += oc.hc, row.fragile_invalid += oc.invalid;
      cc += oc.ccorr, cb += oc.cber, chc += oc.chc;
      row.structure_lost |= oc.lost;
    }
    const double n = std::max(1, row.runs);
    row.msdm = msdm_every_run ? msdm_sum / n : -1;
    if (o_.compare) row.compare_correlation = cc / n, row.compare_ber = cb / n, row.compare_hc_intact = chc / n;
    row.mrms /= n, row.hd /= n, row.correlation /= n, row.ber /= n, row.hc_intact /= n, row.fragile_invalid /= n;
    return row;
  }

  ConnectivityRow connectivity_row(const GridLevel& g, const Hierarchy& href) const {
    AttackOptions a = g.attack;
    a.seed = 1;
    const AttackResult r = apply_attacks(marked_, a);
    ConnectivityRow row;
    row.label = g.label;
    row.description = a.describe();
    row.vertices = r.mesh.num_vertices();
    const auto t0 = Clock::now();
    const InformedExtraction x =
        extract_informed(r.mesh, marked_, href, keys_, o_.params, static_cast<int>(o_.robust.size()), o_.robust);
    row.ms = ms_since(t0);
    row.rms_residual = x.registration.rms_residual;
    if (x.robust) {
      row.informed_correlation = x.robust->correlation.value_or(0);
      row.informed_intact = x.robust->intact;
      row.erased_edges = x.robust->erased_edges;
      row.marked_edges = x.robust->edges_used;
    }
    const Hierarchy ha = analyze(r.mesh, analysis_options(o_.params));
    row.structure_lost = ha.num_levels() < 1;
    if (!row.structure_lost) {
      try {
        row.blind_correlation = *extract_robust(ha, static_cast<int>(o_.robust.size()), keys_, o_.params.robust, o_.robust).correlation;
      } catch (const Error&) {
      }
    }
    if (o_.compare) row.compare_blind_correlation = blind_correlation(apply_attacks(cmarked_, a).mesh, keys_, cparams_, o_.robust);
    return row;
  }

  // ROC run i: `right` and `wrong` get one correlation per attack.
  void roc_run(int i, const std::vector<GridLevel>& attacks, double* right, double* wrong) const {
    const Keys k = Keys::from_passphrase("roc key " + std::to_string(i));
    const Keys wk = Keys::from_passphrase("roc wrong key " + std::to_string(i));
    const Bits payload = random_bits(1000 + i, static_cast<int>(o_.robust.size()));
    const Bits other = random_bits(500000 + i, static_cast<int>(o_.robust.size()));
    EmbedRequest rq;
    rq.robust = payload;
    const Mesh m = embed_copy(mesh_, rq, k, o_.params, nullptr);
    for (size_t a = 0; a < attacks.size(); ++a) {
      AttackOptions at = attacks[a].attack;
      at.seed = static_cast<std::uint64_t>(i + 1);
      const Hierarchy ha = analyze(apply_attacks(m, at).mesh, analysis_options(o_.params));
      double cr = 0, cw = 0;
      if (ha.num_levels() >= 1) {
        try {
          cr = *extract_robust(ha, static_cast<int>(payload.size()), k, o_.params.robust, payload).correlation;
          cw = *extract_robust(ha, static_cast<int>(payload.size()), wk, o_.params.robust, other).correlation;
        } catch (const Error&) {
        }
      }
      right[a] = cr;
      wrong[a] = cw;
    }
  }

  const EvalOptions& o_;
  Progress& progress_;
  Mesh mesh_;
  std::unique_ptr<tbb::global_control> limit_;
  const Keys keys_;
  EvalResult res_;
  EmbedRequest req_;
  Mesh marked_, cmarked_;
  WatermarkParams cparams_;  // the compared robust configuration's
  DistanceOptions dopt_;
  std::mutex mu_;
  int done_ = 0, total_ = 0;
};

}  // namespace

EvalResult evaluate(const Mesh& input, const EvalOptions& o, Progress& progress) {
  Evaluation e(input, o, progress);
  e.mark();
  e.run_grid();
  e.read_connectivity_attacks();
  e.run_roc();
  return e.take();
}

}  // namespace hwm
