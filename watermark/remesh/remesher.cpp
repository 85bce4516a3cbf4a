#include "remesh/remesher.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <numbers>
#include <optional>
#include <unordered_map>

#include "attacks/subdivision.h"
#include "core/digits.h"
#include "core/error.h"
#include "core/stopwatch.h"
#include "core/topology.h"
#include "metrics/closest_point.h"
#include "metrics/hausdorff.h"
#include "remesh/maps.h"
#include "remesh/surface_mover.h"
#include "remesh/surface_repair.h"

namespace hwm {

using namespace remesh_detail;

namespace {

// A triangle's smallest angle in degrees and its aspect ratio (circumradius / (2 inradius), 1 for
// equilateral, infinite without area).
std::pair<double, double> triangle_quality(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double la = norm(b - c), lb = norm(c - a), lc = norm(a - b);
  const double area = 0.5 * norm(cross(b - a, c - a));
  auto angle = [](const Vec3& u, const Vec3& v) { return std::atan2(norm(cross(u, v)), dot(u, v)) * 180 / std::numbers::pi; };
  const double m0 = std::min({angle(b - a, c - a), angle(a - b, c - b), angle(a - c, b - c)});
  const double s = 0.5 * (la + lb + lc);
  const double aspect = area > 0 ? (la * lb * lc / (4 * area)) / (2 * area / s) : INFINITY;
  return {m0, aspect};
}

std::string percent(double x) { return percent_text(x, 3); }

}  // namespace

void remesh_quality(const Mesh& m, const Mesh& reference, RemeshReport& r) {
  double min_angle = 180, sum_min = 0, max_aspect = 0, sum_aspect = 0;
  for (const Tri& t : m.faces) {
    const auto [m0, aspect] = triangle_quality(m.points[t[0]], m.points[t[1]], m.points[t[2]]);
    min_angle = std::min(min_angle, m0);
    sum_min += m0;
    max_aspect = std::max(max_aspect, aspect);
    sum_aspect += std::isfinite(aspect) ? aspect : 0;
  }
  const double nf = std::max<size_t>(1, m.faces.size());
  r.min_angle_deg = min_angle;
  r.mean_min_angle_deg = sum_min / nf;
  r.max_aspect = max_aspect;
  r.mean_aspect = sum_aspect / nf;
  const TriangleBvh ref(reference);
  r.flipped = static_cast<int>(flipped_faces(m, reference, ref).size());
  const MeshDistance d = mesh_distance(reference, m);
  const double diag = bounding_box(reference.points).diagonal();
  r.hd = d.hd, r.rms = d.mrms, r.hd_relative = d.hd / diag, r.rms_relative = d.mrms / diag;
}

std::vector<std::string> missed_targets(const RemeshReport& r, const RemeshOptions& o) {
  std::vector<std::string> out;
  if (!(r.hd_relative <= o.max_hd)) out.push_back("HD " + percent(r.hd_relative) + " > " + percent(o.max_hd));
  if (!(r.rms_relative <= o.max_rms)) out.push_back("RMS " + percent(r.rms_relative) + " > " + percent(o.max_rms));
  if (r.flipped > o.max_flipped) out.push_back(std::to_string(r.flipped) + " flipped triangles > " + std::to_string(o.max_flipped));
  if (!(r.min_angle_deg >= o.min_angle_deg)) {
    char b[96];
    std::snprintf(b, sizeof b, "min angle %.3g deg < %.3g deg", r.min_angle_deg, o.min_angle_deg);
    out.push_back(b);
  }
  // The coarser levels carry the robust mark: the same floor and no fold there either.
  for (const LevelQuality& q : r.level_quality) {
    if (q.level == r.levels) continue;
    char b[128];
    if (q.flipped > o.max_flipped) {
      std::snprintf(b, sizeof b, "%d flipped triangles at level %d > %d", q.flipped, q.level, o.max_flipped);
      out.push_back(b);
    }
    if (!(q.min_angle_deg >= o.min_angle_deg)) {
      std::snprintf(b, sizeof b, "min angle %.3g deg at level %d < %.3g deg", q.min_angle_deg, q.level, o.min_angle_deg);
      out.push_back(b);
    }
  }
  return out;
}

void check_remesh_options(const RemeshOptions& o) {
  const auto refuse = [](const std::string& option, const std::string& field, const std::string& range, double v) {
    char b[64];
    std::snprintf(b, sizeof b, "%.17g", v);
    throw InvalidParameter(option + " must be " + range + ", not " + b, field);
  };
  if (o.levels < 1 || o.levels > 8) refuse("--levels", "levels", "between 1 and 8", o.levels);
  if (o.base_vertices < 4) refuse("--base-vertices", "base_vertices", "at least 4", o.base_vertices);
  const std::pair<const char*, int> rounds[] = {{"passes", o.passes},           {"relax-rounds", o.relax_rounds},
                                                {"coverage-rounds", o.coverage_rounds}, {"iterations", o.iterations},
                                                {"repair-rounds", o.repair_rounds}, {"angle-rounds", o.angle_rounds}};
  for (const auto& [name, v] : rounds) {
    std::string field = name;
    std::replace(field.begin(), field.end(), '-', '_');
    if (v < 0) refuse(std::string("--") + name, field, "a count >= 0", v);
  }
  if (!(o.min_angle_deg >= 0 && o.min_angle_deg <= 20)) refuse("--min-angle", "min_angle_deg", "in [0, 20] degrees", o.min_angle_deg);
  if (!(o.max_hd > 0)) refuse("--max-hd", "max_hd_relative", "a positive percentage of the diagonal", o.max_hd * 100);
  if (!(o.max_rms > 0)) refuse("--max-rms", "max_rms_relative", "a positive percentage of the diagonal", o.max_rms * 100);
  if (o.max_flipped < 0) refuse("--max-flipped", "max_flipped", "a count >= 0", o.max_flipped);
  if (!(o.coverage >= 0 && o.coverage <= 1)) refuse("--coverage", "coverage", "in [0, 1]", o.coverage);
  if (!(o.relaxation >= 0 && o.relaxation <= 1)) refuse("--relaxation", "relaxation", "in [0, 1]", o.relaxation);
}

namespace {

// The input checked for the remesher: one manifold component with more vertices than the base asks for.
Topology checked_input_topology(const Mesh& input, const RemeshOptions& o) {
  check_remesh_options(o);
  Topology topo;
  const TopologyIssue issue = topo.build(input.faces, input.num_vertices());
  if (issue.kind != TopologyIssue::kNone) throw MeshError("not a manifold triangle mesh: " + issue.describe());
  const int components = topo.count_components();
  if (components != 1)
    throw MeshError("the mesh has " + std::to_string(components) +
                    " connected components; the remesher takes one (split the file and remesh each part)");
  if (o.base_vertices >= input.num_vertices())
    throw ParameterError("--base-vertices " + std::to_string(o.base_vertices) + " is not below the input's " +
                         std::to_string(input.num_vertices()) + " vertices");
  return topo;
}

// J levels of 1-to-4 refinement of the base, mapped onto the input; `on_input` gets where each vertex lies.
// subdivide() lists the 4^J faces of base face f at f 4^J .. (f + 1) 4^J - 1, so each vertex's weights in its
// base face come from its refined position.
Mesh refined_base_on_input(const BaseParametrization& domain, int levels, std::vector<SurfacePoint>& on_input) {
  Mesh cur = subdivide(domain.base(), SubdivisionScheme::kMidpoint, levels);
  std::vector<SurfacePoint> on_base(cur.num_vertices());
  std::vector<std::uint8_t> done(cur.num_vertices(), 0);
  const Mesh& b = domain.base();
  for (int f = 0; f < cur.num_faces(); ++f) {
    const Tri& bt = b.faces[f >> (2 * levels)];
    for (int v : cur.faces[f]) {
      if (done[v]) continue;
      done[v] = 1;
      on_base[v] = {bt, barycentric(cur.points[v], b.points[bt[0]], b.points[bt[1]], b.points[bt[2]])};
    }
  }
  cur.points = domain.to_input(on_base, &on_input);
  return cur;
}

// Each vertex's input face and barycentric weights, from the map's surface points.
std::vector<OnInput> places_on_input(const Mesh& input, const Mesh& cur, const std::vector<SurfacePoint>& on_input) {
  std::unordered_map<std::uint64_t, int> face_of;
  for (int f = 0; f < input.num_faces(); ++f) face_of[triangle_key(input.faces[f][0], input.faces[f][1], input.faces[f][2])] = f;
  std::vector<OnInput> where(cur.num_vertices());
  for (int v = 0; v < cur.num_vertices(); ++v) {
    const SurfacePoint& p = on_input[v];
    const int f = face_of.at(triangle_key(p.tri[0], p.tri[1], p.tri[2]));
    where[v] = {f, barycentric(cur.points[v], input.points[input.faces[f][0]], input.points[input.faces[f][1]],
                               input.points[input.faces[f][2]])};
  }
  return where;
}

// One pass over the remesh. Relaxation of every vertex off the features, for evenly spread vertices (the map
// leaves them as uneven as its stretch; the WCVs of an uneven mesh are mostly tangential, and an attacker's
// smoothing moves exactly those), except in the last pass. Coverage, untangling and repair then undo what it
// cost at tips and creases. The repair may need to pass a triangle below the floor to unfold another: it runs
// without the floor, and the angles are raised again after it (the mover then never folds a triangle).
void improve_pass(SurfaceMover& mover, Mesh& cur, const Mesh& input, const RemeshOptions& o, int pass) {
  for (int r = 0; pass + 1 < o.passes && r < o.relax_rounds; ++r)
    for (int v = 0; v < cur.num_vertices(); ++v)
      if (mover.kind(v) != SurfaceMover::Kind::kFree || !mover.on_feature(v)) mover.move(v, mover.relaxed(v, o.relaxation));
  if (o.coverage > 0 && o.coverage_rounds > 0) {
    std::vector<Vec3> sample_normals;
    const std::vector<Vec3> samples = area_samples(input, 4LL * cur.num_vertices(), 0x72656d657368ULL + pass, &sample_normals);
    cover_protrusions(mover, cur, samples, sample_normals, o.coverage_rounds, o.coverage);
  }
  untangle(mover, cur, o.iterations, o.relaxation);
  mover.set_base_frozen(false);
  mover.set_strict(true);
  improve_angles(mover, cur, o.min_angle_deg, o.angle_rounds);
  mover.set_angle_floor(0);
  repair_folds(mover, cur, o.repair_rounds);
  mover.set_angle_floor(o.min_angle_deg);
  improve_angles(mover, cur, o.min_angle_deg, o.angle_rounds);
  mover.set_strict(false);
  mover.set_base_frozen(true);
}

// The report of a remesh `m` of `input` on `base`: its quality, level by level (levels 0 .. J - 1: the base
// refined j times, subdivide() keeping the coarser vertices first), and the targets it misses.
RemeshReport assess_remesh(const Mesh& m, const Mesh& input, const Mesh& base, const RemeshOptions& o) {
  RemeshReport r;
  r.base_vertices = base.num_vertices();
  r.levels = o.levels;
  r.vertices = m.num_vertices();
  r.faces = m.num_faces();
  remesh_quality(m, input, r);
  const TriangleBvh ref(input);
  Mesh level = base;
  for (int j = 0; j <= o.levels; ++j) {
    if (j > 0) level = subdivide(level, SubdivisionScheme::kMidpoint, 1);
    LevelQuality q;
    q.level = j, q.vertices = level.num_vertices(), q.faces = level.num_faces();
    if (j == o.levels) {
      q.min_angle_deg = r.min_angle_deg, q.max_aspect = r.max_aspect, q.flipped = r.flipped;
    } else {
      Mesh at = level;
      std::copy(m.points.begin(), m.points.begin() + level.num_vertices(), at.points.begin());
      q.min_angle_deg = 180;
      for (const Tri& t : at.faces) {
        const auto [m0, aspect] = triangle_quality(at.points[t[0]], at.points[t[1]], at.points[t[2]]);
        q.min_angle_deg = std::min(q.min_angle_deg, m0), q.max_aspect = std::max(q.max_aspect, aspect);
      }
      q.flipped = static_cast<int>(flipped_faces(at, input, ref).size());
    }
    r.level_quality.push_back(q);
  }
  r.missed = missed_targets(r, o);
  return r;
}

}  // namespace

// The base (decimation and parametrisation, remesh/maps.h), its refinement mapped onto the input, the passes
// of the surface mover, then the best of the states reached.
Mesh remesh(const Mesh& input, const RemeshOptions& o, RemeshReport* report, Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const Topology topo = checked_input_topology(input, o);
  const BaseParametrization domain(input, o.base_vertices, progress);
  progress.update(0.3);
  std::vector<SurfacePoint> on_input;
  Mesh cur = refined_base_on_input(domain, o.levels, on_input);
  progress.update(0.5);
  std::vector<std::vector<Vec3>> snapshots;
  {
    std::vector<OnInput> where = places_on_input(input, cur, on_input);
    const TriangleBvh input_index(input, SpatialIndex::kGrid);
    SurfaceMover mover(cur, where, input, topo, input_index);
    mover.set_angle_floor(o.min_angle_deg);
    mover.set_coarse_levels(domain.base(), o.levels);
    mover.set_base_frozen(true);
    snapshots.push_back(cur.points);  // the map's own placement
    for (int pass = 0; pass < o.passes; ++pass) {
      improve_pass(mover, cur, input, o, pass);
      if (pass + 1 < o.passes) snapshots.push_back(cur.points);
      progress.update(0.5 + 0.45 * (pass + 1) / o.passes);
      progress.check();
    }
  }
  // When the output misses a target, the states after the earlier passes and the map's own placement are
  // assessed too, latest first, and the one that misses least is returned (on a piecewise flat input the map
  // alone can be exact, and the passes only cost it).
  RemeshReport best = assess_remesh(cur, input, domain.base(), o);
  for (auto it = snapshots.rbegin(); !best.targets_met() && it != snapshots.rend(); ++it) {
    progress.check();
    Mesh earlier = cur;
    earlier.points = std::move(*it);
    RemeshReport r = assess_remesh(earlier, input, domain.base(), o);
    if (r.missed.size() < best.missed.size()) best = std::move(r), cur = std::move(earlier);
  }
  if (report) {
    *report = std::move(best);
    report->ms = ms_since(t0);
  }
  progress.update(1.0);
  return cur;
}

Mesh remesh_auto(const Mesh& input, const RemeshOptions& o, const AutoBase& a, RemeshReport* report, Progress& progress) {
  if (!(a.growth > 1.05 && a.growth <= 4)) throw InvalidParameter("the base size growth must be in (1.05, 4]");
  if (!(a.budget_s > 0)) throw InvalidParameter("--budget must be a positive number of seconds");
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<RemeshTry> tried;
  Mesh best;
  RemeshReport best_report;
  bool have = false;
  auto worse = [](const RemeshReport& x, const RemeshReport& y) {  // x misses more than y
    return x.missed.size() != y.missed.size() ? x.missed.size() > y.missed.size() : x.hd_relative > y.hd_relative;
  };
  RemeshOptions at = o;
  double last_s = 0;
  for (int k = 0;; ++k) {
    const double elapsed = ms_since(t0) / 1000;
    if (k > 0 && (at.base_vertices >= input.num_vertices() || elapsed + last_s * a.growth > a.budget_s)) break;
    // progress: the budget's share of each try, as far as it can be told
    progress.set_range(std::min(0.95, elapsed / a.budget_s), std::min(0.99, (elapsed + std::max(last_s * a.growth, 1.0)) / a.budget_s));
    RemeshReport r;
    Mesh m;
    try {
      m = remesh(input, at, &r, progress);
    } catch (...) {
      progress.set_range(0, 1);
      throw;
    }
    last_s = r.ms / 1000;
    tried.push_back({at.base_vertices, r.hd_relative, r.rms_relative, r.min_angle_deg, r.ms, r.flipped, r.targets_met()});
    if (!have || worse(best_report, r)) best = std::move(m), best_report = r, have = true;
    if (r.targets_met()) break;
    at.base_vertices = static_cast<int>(std::lround(at.base_vertices * a.growth));
  }
  progress.set_range(0, 1);
  progress.update(1.0);
  if (report) {
    *report = best_report;
    report->tried = std::move(tried);
    report->ms = ms_since(t0);
  }
  return best;
}

}  // namespace hwm
