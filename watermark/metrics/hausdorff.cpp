#include "metrics/hausdorff.h"

#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/mesh_stats.h"
#include "keys/keys.h"
#include "metrics/closest_point.h"

namespace hwm {

namespace {

double total_area(const Mesh& m) {
  double a = 0;
  for (const Tri& t : m.faces) a += 0.5 * norm(cross(m.points[t[1]] - m.points[t[0]], m.points[t[2]] - m.points[t[0]]));
  return a;
}

// Metro 4.07 (vcglib apps/metro/sampling.h, default flags VERTEX | EDGE | FACE | SIMILAR): the remaining
// target after each stage sets the density of the next, with fractional samples carried from element to
// element in file order.
void metro_samples(const Mesh& m, long long target, std::vector<Vec3>& out) {
  const double area = total_area(m);
  for (const Vec3& p : m.points) out.push_back(p);
  long long remaining = target;
  if (remaining <= static_cast<long long>(out.size()) || !(area > 0)) return;
  remaining -= static_cast<long long>(out.size());
  double per_area = static_cast<double>(remaining) / area;
  const double per_length = std::sqrt(per_area);
  double decimal = 0;
  for (const auto& e : unique_edges(m.faces, m.num_vertices())) {
    const Vec3 v0 = m.points[e[0]], v1 = m.points[e[1]];
    decimal += norm(v1 - v0) * per_length;
    const int n = static_cast<int>(decimal);
    for (int i = 1; i < n; ++i) {
      const double t = static_cast<double>(i) / n;
      out.push_back(v0 * t + v1 * (1 - t));
    }
    decimal -= n;
  }
  remaining -= static_cast<long long>(out.size());  // Metro subtracts the running total, vertices included
  if (remaining <= 0) return;
  per_area = static_cast<double>(remaining) / area;
  decimal = 0;
  for (const Tri& t : m.faces) {
    const Vec3 v0 = m.points[t[0]], v1 = m.points[t[1]], v2 = m.points[t[2]];
    decimal += 0.5 * norm(cross(v1 - v0, v2 - v0)) * per_area;
    int n = static_cast<int>(decimal);
    const int requested = n;
    if (n > 0) {
      const int k = static_cast<int>((std::sqrt(1.0 + 8.0 * n) + 5.0) / 2.0);  // samples per edge
      const Vec3 d1 = (v1 - v0) / static_cast<double>(k - 1), d2 = (v2 - v0) / static_cast<double>(k - 1);
      n = 0;
      for (int i = 1; i < k - 1; ++i)
        for (int j = 1; j < k - 1 - i; ++j, ++n) out.push_back(v0 + d1 * static_cast<double>(i) + d2 * static_cast<double>(j));
    }
    // The carry drops what was asked, not what the similar-triangle grid placed (as Metro's counter does),
    // so faces get slightly fewer samples than the target: measured closest to Metro 4.07's output.
    decimal -= requested;
  }
}

// Stratified area sampling: each face gets its share (fractions carried over), placed uniformly at random.
void area_samples(const Mesh& m, long long target, std::vector<Vec3>& out) {
  const double area = total_area(m);
  if (!(area > 0)) {
    out = m.points;
    return;
  }
  KeyedStream s(seed_key(0x6d6574726fULL), 1);
  const double per_area = static_cast<double>(target) / area;
  double decimal = 0;
  for (const Tri& t : m.faces) {
    const Vec3 v0 = m.points[t[0]], v1 = m.points[t[1]], v2 = m.points[t[2]];
    decimal += 0.5 * norm(cross(v1 - v0, v2 - v0)) * per_area;
    const int n = static_cast<int>(decimal);
    for (int i = 0; i < n; ++i) {
      double u = s.next_double(), v = s.next_double();
      if (u + v > 1) u = 1 - u, v = 1 - v;
      out.push_back(v0 + (v1 - v0) * u + (v2 - v0) * v);
    }
    decimal -= n;
  }
}

OneSidedDistance summarize(const std::vector<double>& d) {
  OneSidedDistance r;
  r.samples = static_cast<long long>(d.size());
  double sum = 0, sum2 = 0;
  for (double x : d) {
    r.max = std::max(r.max, x);
    sum += x;
    sum2 += x * x;
  }
  if (!d.empty()) {
    r.mean = sum / static_cast<double>(d.size());
    r.rms = std::sqrt(sum2 / static_cast<double>(d.size()));
  }
  return r;
}

}  // namespace

std::vector<Vec3> surface_samples(const Mesh& from, SamplingMode mode, long long samples) {
  std::vector<Vec3> out;
  out.reserve(static_cast<size_t>(std::max<long long>(samples, from.num_vertices())) + from.points.size());
  if (mode == SamplingMode::kMetro) metro_samples(from, samples, out);
  else area_samples(from, samples, out);
  return out;
}

std::vector<double> distances_to_surface(const std::vector<Vec3>& points, const TriangleBvh& surface, int threads) {
  std::vector<double> d(points.size());
  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  constexpr size_t kChunk = 2048;
  const size_t chunks = (points.size() + kChunk - 1) / kChunk;
  tbb::parallel_for(size_t{0}, chunks, [&](size_t c) {
    const size_t b = c * kChunk, e = std::min(points.size(), b + kChunk);
    int hint = -1;
    for (size_t i = b; i < e; ++i) {
      // Consecutive samples are close: the previous answer's face gives a tight starting bound.
      const ClosestHit h = surface.closest_from(points[i], hint);
      d[i] = std::sqrt(h.distance2);
      hint = h.face;
    }
  });
  return d;
}

MeshDistance mesh_distance(const Mesh& a, const Mesh& b, const DistanceOptions& o, Progress& progress) {
  long long n = o.samples;
  if (n <= 0) n = o.sampling == SamplingMode::kMetro ? 10LL * std::max(a.num_faces(), b.num_faces()) : 2000000;
  MeshDistance r;
  r.bbox_diagonal = bounding_box(a.points).diagonal();
  const TriangleBvh ta(a), tb(b);
  progress.update(0.05);
  const std::vector<double> dab = distances_to_surface(surface_samples(a, o.sampling, n), tb, o.threads);
  progress.update(0.5);
  const std::vector<double> dba = distances_to_surface(surface_samples(b, o.sampling, n), ta, o.threads);
  r.ab = summarize(dab);
  r.ba = summarize(dba);
  r.hd = std::max(r.ab.max, r.ba.max);
  r.mrms = std::max(r.ab.rms, r.ba.rms);
  if (o.vertex_fields) {
    if (o.sampling == SamplingMode::kMetro) {  // Metro's samples start with the vertices
      r.field_a.assign(dab.begin(), dab.begin() + a.num_vertices());
      r.field_b.assign(dba.begin(), dba.begin() + b.num_vertices());
    } else {
      r.field_a = distances_to_surface(a.points, tb, o.threads);
      r.field_b = distances_to_surface(b.points, ta, o.threads);
    }
  }
  progress.update(1.0);
  return r;
}

}  // namespace hwm
