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
  for (const Tri& t : m.faces) a += 0.5 * norm(face_normal(m.points, t));
  return a;
}

// Metro 4.07 (vcglib apps/metro/sampling.h, default flags VERTEX | EDGE | FACE | SIMILAR): the remaining
// target after each stage sets the density of the next, with fractional samples carried from element to
// element in file order. The plan records, face by face, the vertices and edges the face is first to use
// (the order of Metro's vertex and edge stages follows vertex and first-use order), how many samples each
// edge gets and how many each face asks for; sampling or measuring then runs face by face from it.
struct MetroPlan {
  std::vector<int> vertex_order;     // face corners in first-use order, then vertices of no face
  struct Edge {
    int a, b, n;  // n - 1 samples strictly inside the edge
  };
  std::vector<Edge> edges;         // with at least one sample, owned by faces in order
  // Per face, together (the faces are measured out of file order, one cache line each): it owns
  // vertex_order[vertex_begin .. vertex_end) and edges[edge_begin .. edge_end), and asks for `request`
  // face samples (similar-triangle grid, see below).
  struct Face {
    int vertex_begin = 0, vertex_end = 0, edge_begin = 0, edge_end = 0, request = 0;
  };
  std::vector<Face> face;
  int faceless_begin = 0;  // vertex_order[faceless_begin ..): the vertices of no face
};

MetroPlan metro_plan(const Mesh& m, long long target) {
  MetroPlan plan;
  const int nf = m.num_faces(), nv = m.num_vertices();
  std::vector<char> used(nv, 0);
  plan.face.resize(nf);
  for (int f = 0; f < nf; ++f) {
    plan.face[f].vertex_begin = static_cast<int>(plan.vertex_order.size());
    for (int v : m.faces[f])
      if (!used[v]) used[v] = 1, plan.vertex_order.push_back(v);
    plan.face[f].vertex_end = static_cast<int>(plan.vertex_order.size());
  }
  plan.faceless_begin = static_cast<int>(plan.vertex_order.size());
  for (int v = 0; v < nv; ++v)
    if (!used[v]) plan.vertex_order.push_back(v);
  const double area = total_area(m);
  long long remaining = target;
  if (remaining <= nv || !(area > 0)) return plan;
  remaining -= nv;
  double per_area = static_cast<double>(remaining) / area;
  const double per_length = std::sqrt(per_area);
  double decimal = 0;
  long long edge_samples = 0;
  // unique_edges lists each face's new edges, in corner order, when it reaches the face: walking the faces
  // again in order, the next listed edge is always one of the current face's.
  const std::vector<std::array<int, 2>> edges = unique_edges(m.faces, nv);
  size_t next = 0;
  for (int f = 0; f < nf; ++f) {
    const Tri& t = m.faces[f];
    plan.face[f].edge_begin = static_cast<int>(plan.edges.size());
    for (int i = 0; i < 3 && next < edges.size(); ++i) {
      const int lo = std::min(t[i], t[(i + 1) % 3]), hi = std::max(t[i], t[(i + 1) % 3]);
      if (edges[next][0] != lo || edges[next][1] != hi) continue;
      ++next;
      decimal += norm(m.points[hi] - m.points[lo]) * per_length;
      const int n = static_cast<int>(decimal);
      if (n >= 2) plan.edges.push_back({lo, hi, n}), edge_samples += n - 1;
      decimal -= n;
    }
    plan.face[f].edge_end = static_cast<int>(plan.edges.size());
  }
  remaining -= nv + edge_samples;  // Metro subtracts the running total, vertices included
  if (remaining <= 0) return plan;
  per_area = static_cast<double>(remaining) / area;
  decimal = 0;
  for (int f = 0; f < nf; ++f) {
    const Tri& t = m.faces[f];
    const Vec3 v0 = m.points[t[0]], v1 = m.points[t[1]], v2 = m.points[t[2]];
    decimal += 0.5 * norm(cross(v1 - v0, v2 - v0)) * per_area;
    const int n = static_cast<int>(decimal);
    plan.face[f].request = n;
    // The carry drops what was asked, not what the similar-triangle grid placed (as Metro's counter does),
    // so faces get slightly fewer samples than the target: measured closest to Metro 4.07's output.
    decimal -= n;
  }
  return plan;
}

// Calls emit(point) for the samples Metro places inside edge e and on face f (the vertices are separate).
template <class Emit>
void metro_edge_samples(const Mesh& m, const MetroPlan::Edge& e, Emit&& emit) {
  const Vec3 v0 = m.points[e.a], v1 = m.points[e.b];
  for (int i = 1; i < e.n; ++i) {
    const double t = static_cast<double>(i) / e.n;
    emit(v0 * t + v1 * (1 - t));
  }
}

template <class Emit>
void metro_face_samples(const Mesh& m, int f, int request, Emit&& emit) {
  if (request <= 0) return;
  const Tri& t = m.faces[f];
  const Vec3 v0 = m.points[t[0]], v1 = m.points[t[1]], v2 = m.points[t[2]];
  const int k = static_cast<int>((std::sqrt(1.0 + 8.0 * request) + 5.0) / 2.0);  // samples per edge
  const Vec3 d1 = (v1 - v0) / static_cast<double>(k - 1), d2 = (v2 - v0) / static_cast<double>(k - 1);
  for (int i = 1; i < k - 1; ++i)
    for (int j = 1; j < k - 1 - i; ++j) emit(v0 + d1 * static_cast<double>(i) + d2 * static_cast<double>(j));
}

// Metro's sample set in Metro's order: every vertex, then the edges, then the faces.
void metro_samples(const Mesh& m, long long target, std::vector<Vec3>& out) {
  const MetroPlan plan = metro_plan(m, target);
  for (const Vec3& p : m.points) out.push_back(p);
  auto emit = [&](const Vec3& p) { out.push_back(p); };
  for (const MetroPlan::Edge& e : plan.edges) metro_edge_samples(m, e, emit);
  for (int f = 0; f < m.num_faces(); ++f) metro_face_samples(m, f, plan.face[f].request, emit);
}

// Running max, sum and sum of squares of a block of distances; blocks are combined in a fixed order, so
// the totals do not depend on how blocks are spread over threads.
struct Accumulator {
  double max = 0, sum = 0, sum2 = 0;
  long long count = 0;
  void add(double x) {
    max = std::max(max, x);
    sum += x;
    sum2 += x * x;
    ++count;
  }
  void merge(const Accumulator& o) {
    max = std::max(max, o.max);
    sum += o.sum;
    sum2 += o.sum2;
    count += o.count;
  }
  OneSidedDistance result() const {
    OneSidedDistance r;
    r.samples = count;
    r.max = max;
    if (count > 0) {
      r.mean = sum / static_cast<double>(count);
      r.rms = std::sqrt(sum2 / static_cast<double>(count));
    }
    return r;
  }
};

std::unique_ptr<tbb::global_control> limit_threads(int threads) {
  if (threads <= 0) return nullptr;
  return std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
}

// Metro's samples of `from` measured against `to`, face by face in the coherent order `visit`, without
// storing the samples: each face's own vertices (those it is first to use in file order), then its own
// edges, then its face samples, so consecutive queries are neighbours on the surface and each answer is a
// tight hint for the next. Vertices of no face come last. `field`, when not null, receives the distance of
// every vertex.
OneSidedDistance metro_distance(const Mesh& from, const std::vector<int>& visit, long long target, const TriangleBvh& to,
                                int threads, std::vector<double>* field, const Progress& progress) {
  const MetroPlan plan = metro_plan(from, target);
  const int nf = from.num_faces();
  if (field) field->assign(from.num_vertices(), 0.0);
  constexpr int kFacesPerBlock = 512, kAhead = 8;
  const int blocks = (nf + kFacesPerBlock - 1) / kFacesPerBlock + 1;  // the last one: vertices of no face
  std::vector<Accumulator> acc(blocks);
  const auto limit = limit_threads(threads);
  tbb::parallel_for(0, blocks, [&](int bi) {
    Accumulator& a = acc[bi];
    int hint = -1;
    unsigned measured = 0;
    auto measure = [&](const Vec3& p) {
      // A cancel lands within a few thousand queries, even in a block of huge faces with most of the samples.
      if ((++measured & 1023u) == 0) progress.check();
      const ClosestHit h = to.closest_from(p, hint);
      hint = h.face;
      const double d = std::sqrt(h.distance2);
      a.add(d);
      return d;
    };
    auto vertex = [&](int v) {
      const double d = measure(from.points[v]);
      if (field) (*field)[v] = d;
    };
    if (bi == blocks - 1) {
      for (int i = plan.faceless_begin; i < static_cast<int>(plan.vertex_order.size()); ++i) vertex(plan.vertex_order[i]);
      return;
    }
    const int f0 = bi * kFacesPerBlock, f1 = std::min(nf, f0 + kFacesPerBlock);
    for (int j = f0; j < f1; ++j) {
      // The faces come out of file order: their plan entries, corners and points are fetched ahead.
      if (j + kAhead < f1) {
        const int g = visit[j + kAhead];
        __builtin_prefetch(&plan.face[g]);
        __builtin_prefetch(&from.faces[g]);
      }
      if (j + kAhead / 2 < f1) {
        const int g = visit[j + kAhead / 2];
        for (int v : from.faces[g]) __builtin_prefetch(&from.points[v]);
        __builtin_prefetch(plan.vertex_order.data() + plan.face[g].vertex_begin);
        __builtin_prefetch(plan.edges.data() + plan.face[g].edge_begin);
      }
      const int f = visit[j];
      const MetroPlan::Face& fp = plan.face[f];
      for (int i = fp.vertex_begin; i < fp.vertex_end; ++i) vertex(plan.vertex_order[i]);
      for (int i = fp.edge_begin; i < fp.edge_end; ++i) metro_edge_samples(from, plan.edges[i], measure);
      metro_face_samples(from, f, fp.request, measure);
    }
  });
  Accumulator total;
  for (const Accumulator& x : acc) total.merge(x);
  return total.result();
}

OneSidedDistance summarize(const std::vector<double>& d) {
  Accumulator a;
  for (double x : d) a.add(x);
  return a.result();
}

}  // namespace

std::vector<Vec3> area_samples(const Mesh& m, long long samples, std::uint64_t seed, std::vector<Vec3>* normals) {
  const double area = total_area(m);
  if (!(area > 0)) {
    if (normals) normals->assign(m.points.size(), Vec3{});
    return m.points;
  }
  std::vector<Vec3> out;
  out.reserve(static_cast<size_t>(std::max<long long>(samples, 0)) + m.faces.size());
  if (normals) normals->clear();
  KeyedStream s(seed_key(seed), 1);
  const double per_area = static_cast<double>(samples) / area;
  double decimal = 0;
  for (const Tri& t : m.faces) {
    const Vec3 v0 = m.points[t[0]], v1 = m.points[t[1]], v2 = m.points[t[2]];
    const Vec3 n = cross(v1 - v0, v2 - v0);
    decimal += 0.5 * norm(n) * per_area;
    const int k = static_cast<int>(decimal);
    const Vec3 unit = k > 0 && normals ? normalized(n) : Vec3{};
    for (int i = 0; i < k; ++i) {
      double u = s.next_double(), v = s.next_double();
      if (u + v > 1) u = 1 - u, v = 1 - v;
      out.push_back(v0 + (v1 - v0) * u + (v2 - v0) * v);
      if (normals) normals->push_back(unit);
    }
    decimal -= k;
  }
  return out;
}

std::vector<Vec3> surface_samples(const Mesh& from, SamplingMode mode, long long samples) {
  if (mode == SamplingMode::kArea) return area_samples(from, samples, kAreaSamplingSeed);
  std::vector<Vec3> out;
  out.reserve(static_cast<size_t>(std::max<long long>(samples, from.num_vertices())) + from.points.size());
  metro_samples(from, samples, out);
  return out;
}

std::vector<double> distances_to_surface(const std::vector<Vec3>& points, const TriangleBvh& surface, int threads) {
  std::vector<double> d(points.size());
  const auto limit = limit_threads(threads);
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
  const TriangleBvh ta(a, SpatialIndex::kGrid), tb(b, SpatialIndex::kGrid);
  progress.update(0.05);
  if (o.sampling == SamplingMode::kMetro) {  // the vertices are samples: their distances are the fields
    r.ab = metro_distance(a, ta.faces_in_order(), n, tb, o.threads, o.vertex_fields ? &r.field_a : nullptr, progress);
    progress.update(0.5);
    r.ba = metro_distance(b, tb.faces_in_order(), n, ta, o.threads, o.vertex_fields ? &r.field_b : nullptr, progress);
  } else {
    r.ab = summarize(distances_to_surface(surface_samples(a, o.sampling, n), tb, o.threads));
    progress.update(0.5);
    r.ba = summarize(distances_to_surface(surface_samples(b, o.sampling, n), ta, o.threads));
    if (o.vertex_fields) {
      r.field_a = distances_to_surface(a.points, tb, o.threads);
      r.field_b = distances_to_surface(b.points, ta, o.threads);
    }
  }
  r.hd = std::max(r.ab.max, r.ba.max);
  r.mrms = std::max(r.ab.rms, r.ba.rms);
  progress.update(1.0);
  return r;
}

}  // namespace hwm
