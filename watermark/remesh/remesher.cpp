#include "remesh/remesher.h"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "attacks/attacks.h"
#include "attacks/subdivision.h"
#include "core/error.h"
#include "core/stopwatch.h"
#include "core/topology.h"
#include "metrics/closest_point.h"
#include "metrics/hausdorff.h"

namespace hwm {

namespace {

Vec3 face_normal(const Mesh& m, const Tri& t) {
  return cross(m.points[t[1]] - m.points[t[0]], m.points[t[2]] - m.points[t[0]]);
}

std::vector<Vec3> vertex_normals(const Mesh& m) {
  std::vector<Vec3> n(m.points.size());
  for (const Tri& t : m.faces) {
    const Vec3 fn = face_normal(m, t);
    for (int v : t) n[v] += fn;
  }
  for (Vec3& x : n) x = normalized(x);
  return n;
}

// One fitting iteration: two-sided target, tangential relaxation, fold-over guard.
void fit_iteration(Mesh& m, const Topology::Rings& rings, const TriangleBvh& input_bvh, const std::vector<Vec3>& samples,
                   const std::vector<Vec3>& sample_normals, const RemeshOptions& o, bool project_only) {
  const int nv = m.num_vertices();
  std::vector<Vec3> closest(nv);
  const std::vector<Vec3> normals = vertex_normals(m);
  tbb::parallel_for(0, nv, [&](int v) {
    const ClosestHit h = input_bvh.closest_facing(m.points[v], normals[v]);
    closest[v] = h.face >= 0 ? h.point : input_bvh.closest(m.points[v]).point;
  });
  std::vector<Vec3> acc(nv);
  std::vector<double> wsum(nv, 0.0);
  if (!project_only && o.coverage > 0) {
    // Reverse direction: each input sample pulls the corners of its closest remesh triangle.
    const TriangleBvh remesh_bvh(m);
    std::vector<ClosestHit> hits(samples.size());
    tbb::parallel_for(size_t{0}, samples.size(), [&](size_t i) {
      hits[i] = remesh_bvh.closest_facing(samples[i], sample_normals[i]);
      if (hits[i].face < 0) hits[i] = remesh_bvh.closest(samples[i]);
    });
    for (size_t i = 0; i < samples.size(); ++i) {
      const Tri& t = m.faces[hits[i].face];
      const auto w = barycentric(hits[i].point, m.points[t[0]], m.points[t[1]], m.points[t[2]]);
      for (int k = 0; k < 3; ++k) {
        const double wk = std::clamp(w[k], 0.0, 1.0);
        acc[t[k]] += samples[i] * wk;
        wsum[t[k]] += wk;
      }
    }
  }
  std::vector<Vec3> target(nv);
  for (int v = 0; v < nv; ++v) {
    target[v] = closest[v];
    if (!(wsum[v] > 0)) continue;
    // The pull towards the owned samples moves at most half the local edge length per iteration, so that a
    // vertex cannot jump across a gap and span a bridge.
    double edge = 0;
    const int b = rings.offset[v], e = rings.offset[v + 1];
    for (int k = b; k < e; ++k) edge += norm(m.points[rings.vertex[k]] - m.points[v]);
    edge /= std::max(1, e - b);
    Vec3 pull = (acc[v] / wsum[v] - closest[v]) * o.coverage;
    const double len = norm(pull);
    if (len > 0.5 * edge) pull = pull * (0.5 * edge / len);
    target[v] = closest[v] + pull;
  }
  // Tangential relaxation at the targets (normal component removed), so triangles stay well shaped.
  Mesh moved = m;
  moved.points = target;
  if (!project_only && o.relaxation > 0) {
    const std::vector<Vec3> n = vertex_normals(moved);
    for (int v = 0; v < nv; ++v) {
      const int b = rings.offset[v], e = rings.offset[v + 1];
      if (b == e || rings.boundary[v]) continue;
      Vec3 c;
      for (int k = b; k < e; ++k) c += target[rings.vertex[k]];
      Vec3 d = c / static_cast<double>(e - b) - target[v];
      d -= n[v] * dot(d, n[v]);
      moved.points[v] = target[v] + d * o.relaxation;
    }
  }
  // Fold-over guard: a vertex whose move turns one of its faces over stays where it was (a few rounds).
  std::vector<Vec3> before(m.faces.size());
  for (size_t f = 0; f < m.faces.size(); ++f) before[f] = face_normal(m, m.faces[f]);
  for (int round = 0; round < 4; ++round) {
    bool any = false;
    for (size_t f = 0; f < m.faces.size(); ++f) {
      if (dot(face_normal(moved, m.faces[f]), before[f]) > 0) continue;
      for (int v : m.faces[f])
        if (!(moved.points[v] == m.points[v])) moved.points[v] = m.points[v], any = true;
    }
    if (!any) break;
  }
  m.points = std::move(moved.points);
}

// Faces whose normal opposes the normal of the input face nearest to their centroid.
std::vector<int> flipped_faces(const Mesh& m, const Mesh& reference, const TriangleBvh& ref) {
  std::vector<int> out;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Tri& t = m.faces[f];
    const Vec3 c = (m.points[t[0]] + m.points[t[1]] + m.points[t[2]]) / 3.0;
    const ClosestHit h = ref.closest(c);
    if (dot(face_normal(m, t), face_normal(reference, reference.faces[h.face])) < 0) out.push_back(f);
  }
  return out;
}

}  // namespace

void remesh_quality(const Mesh& m, const Mesh& reference, RemeshReport& r) {
  double min_angle = 180, sum_min = 0, max_aspect = 0, sum_aspect = 0;
  for (const Tri& t : m.faces) {
    const Vec3 a = m.points[t[0]], b = m.points[t[1]], c = m.points[t[2]];
    const double la = norm(b - c), lb = norm(c - a), lc = norm(a - b);
    const double area = 0.5 * norm(cross(b - a, c - a));
    auto angle = [](const Vec3& u, const Vec3& v) {
      return std::atan2(norm(cross(u, v)), dot(u, v)) * 180 / std::numbers::pi;
    };
    const double m0 = std::min({angle(b - a, c - a), angle(a - b, c - b), angle(a - c, b - c)});
    min_angle = std::min(min_angle, m0);
    sum_min += m0;
    const double s = 0.5 * (la + lb + lc);
    const double aspect = area > 0 ? (la * lb * lc / (4 * area)) / (2 * area / s) : INFINITY;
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

Mesh remesh(const Mesh& input, const RemeshOptions& o, RemeshReport* report, Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  if (o.levels < 1 || o.levels > 8) throw ParameterError("--levels must be between 1 and 8");
  if (o.base_vertices < 4) throw ParameterError("--base-vertices must be at least 4");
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
  Mesh cur = decimate_to(input, o.base_vertices, progress);
  const int base = cur.num_vertices();
  progress.update(0.1);
  const TriangleBvh input_bvh(input);
  // Coverage samples: uniform by area (stratified per face, fractions carried, a fixed ChaCha20 stream), so
  // that the pull towards uncovered input does not depend on how the input was tessellated.
  std::vector<Vec3> sample_normals;
  const long long final_vertices = static_cast<long long>(base) << (2 * o.levels);
  const std::vector<Vec3> samples =
      area_samples(input, std::max<long long>(4 * final_vertices, 100000), 0x72656d657368ULL, &sample_normals);
  for (int level = 0; level <= o.levels; ++level) {
    if (level > 0) cur = subdivide(cur, SubdivisionScheme::kMidpoint);
    Topology t;
    t.build(cur.faces, cur.num_vertices(), false);
    const Topology::Rings rings = t.rings();
    // Coarse levels move far (they must grow into the parts the base cut off): more iterations and a stronger
    // pull towards uncovered input; fine levels mostly settle on the surface.
    const int iters = level <= 1 ? 2 * o.iterations : o.iterations;
    for (int it = 0; it < iters; ++it) fit_iteration(cur, rings, input_bvh, samples, sample_normals, o, false);
    progress.update(0.1 + 0.85 * (level + 1) / (o.levels + 1));
  }
  // Last, every vertex onto the input surface (fold-over guarded).
  {
    Topology t;
    t.build(cur.faces, cur.num_vertices(), false);
    fit_iteration(cur, t.rings(), input_bvh, samples, sample_normals, o, true);
  }
  if (report) {
    *report = RemeshReport{};
    report->base_vertices = base;
    report->levels = o.levels;
    report->vertices = cur.num_vertices();
    report->faces = cur.num_faces();
    remesh_quality(cur, input, *report);
    report->ms = ms_since(t0);
  }
  progress.update(1.0);
  return cur;
}

}  // namespace hwm
