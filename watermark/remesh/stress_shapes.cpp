#include "remesh/stress_shapes.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <unordered_map>

#include "core/components.h"
#include "attacks/attacks.h"
#include "core/error.h"
#include "core/mesh_stats.h"

namespace hwm {

namespace {

constexpr double kPi = std::numbers::pi;

// ---- signed distances (negative inside) ----

double smin(double a, double b, double k) {
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}
double sphere(const Vec3& p, const Vec3& c, double r) { return norm(p - c) - r; }
// A capsule whose radius goes from ra at a to rb at b (a cone with round ends; the distance is approximate).
double round_cone(const Vec3& p, const Vec3& a, const Vec3& b, double ra, double rb) {
  const Vec3 ab = b - a;
  const double t = std::clamp(dot(p - a, ab) / norm2(ab), 0.0, 1.0);
  return norm(p - (a + ab * t)) - (ra + (rb - ra) * t);
}
double capsule(const Vec3& p, const Vec3& a, const Vec3& b, double r) { return round_cone(p, a, b, r, r); }
double ellipsoid(const Vec3& p, const Vec3& c, const Vec3& r) {
  const Vec3 q{(p.x - c.x) / r.x, (p.y - c.y) / r.y, (p.z - c.z) / r.z};
  return (norm(q) - 1) * std::min({r.x, r.y, r.z});
}
double rounded_box(const Vec3& p, const Vec3& half, double round) {
  const Vec3 q{std::abs(p.x) - half.x + round, std::abs(p.y) - half.y + round, std::abs(p.z) - half.z + round};
  const Vec3 o{std::max(q.x, 0.0), std::max(q.y, 0.0), std::max(q.z, 0.0)};
  return norm(o) + std::min(std::max({q.x, q.y, q.z}), 0.0) - round;
}

using Field = std::function<double(const Vec3&)>;

// ---- marching tetrahedra ----

// The zero set of `f` over the box [lo, hi] sampled every `h`, as a closed manifold: each grid cube is cut
// into the six tetrahedra around its main diagonal (the Kuhn split, the same in every cube, so neighbouring
// cubes agree on their shared faces); a tetrahedron with corners on both sides gives one triangle or two,
// their vertices on the grid edges (one per edge, shared), oriented from inside to outside.
Mesh polygonise(const Field& f, const Vec3& lo, const Vec3& hi, double h) {
  const int nx = static_cast<int>(std::ceil((hi.x - lo.x) / h)) + 1;
  const int ny = static_cast<int>(std::ceil((hi.y - lo.y) / h)) + 1;
  const int nz = static_cast<int>(std::ceil((hi.z - lo.z) / h)) + 1;
  auto id = [&](int i, int j, int k) { return (static_cast<std::int64_t>(k) * ny + j) * nx + i; };
  auto pos = [&](std::int64_t g) {
    const int i = static_cast<int>(g % nx), j = static_cast<int>((g / nx) % ny), k = static_cast<int>(g / (static_cast<std::int64_t>(nx) * ny));
    return Vec3{lo.x + i * h, lo.y + j * h, lo.z + k * h};
  };
  std::vector<double> v(static_cast<size_t>(nx) * ny * nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        double d = f(pos(id(i, j, k)));
        if (i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1) d = std::max(d, h);  // closed
        if (d == 0) d = 1e-12;  // no corner exactly on the surface
        v[id(i, j, k)] = d;
      }
  Mesh m;
  std::unordered_map<std::uint64_t, int> on_edge;
  auto vertex = [&](std::int64_t a, std::int64_t b) {
    if (a > b) std::swap(a, b);
    const std::uint64_t key = static_cast<std::uint64_t>(a) * static_cast<std::uint64_t>(v.size()) + static_cast<std::uint64_t>(b);
    const auto [it, fresh] = on_edge.try_emplace(key, m.num_vertices());
    if (fresh) {
      const double t = std::clamp(v[a] / (v[a] - v[b]), 0.02, 0.98);
      m.points.push_back(pos(a) + (pos(b) - pos(a)) * t);
    }
    return it->second;
  };
  static constexpr int kTets[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
  auto emit = [&](int a, int b, int c, const Vec3& outward) {
    if (a == b || b == c || a == c) return;
    if (dot(cross(m.points[b] - m.points[a], m.points[c] - m.points[a]), outward) < 0) std::swap(b, c);
    m.faces.push_back({a, b, c});
  };
  for (int k = 0; k + 1 < nz; ++k)
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        std::int64_t corner[8];
        for (int b = 0; b < 8; ++b) corner[b] = id(i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1));
        for (const auto& tet : kTets) {
          std::int64_t in[4], out[4];
          int ni = 0, no = 0;
          Vec3 cin, cout;
          for (int c : tet) {
            if (v[corner[c]] < 0) in[ni++] = corner[c], cin += pos(corner[c]);
            else out[no++] = corner[c], cout += pos(corner[c]);
          }
          if (ni == 0 || no == 0) continue;
          const Vec3 outward = cout / static_cast<double>(no) - cin / static_cast<double>(ni);
          if (ni == 1) emit(vertex(in[0], out[0]), vertex(in[0], out[1]), vertex(in[0], out[2]), outward);
          else if (ni == 3) emit(vertex(in[0], out[0]), vertex(in[1], out[0]), vertex(in[2], out[0]), outward);
          else {
            const int a = vertex(in[0], out[0]), b = vertex(in[0], out[1]), c = vertex(in[1], out[1]), d = vertex(in[1], out[0]);
            emit(a, b, c, outward);
            emit(a, c, d, outward);
          }
        }
      }
  return m;
}

// The largest connected component of `m` (the others are grid noise), vertices renumbered in order.
Mesh largest_component(const Mesh& m) {
  const std::vector<int> component = vertex_components(m);
  std::vector<int> count(m.num_vertices(), 0);
  for (const Tri& t : m.faces) ++count[component[t[0]]];
  const int keep = static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
  Mesh out;
  std::vector<int> index(m.num_vertices(), -1);
  for (const Tri& t : m.faces) {
    if (component[t[0]] != keep) continue;
    Tri n;
    for (int k = 0; k < 3; ++k) {
      if (index[t[k]] < 0) index[t[k]] = out.num_vertices(), out.points.push_back(m.points[t[k]]);
      n[k] = index[t[k]];
    }
    out.faces.push_back(n);
  }
  return out;
}

// Marching tetrahedra leave slivers wherever the surface passes near a grid point; a few rounds of
// tangential umbrella smoothing (each vertex halfway to its neighbours' mean, less the part along its normal)
// spread the vertices out without moving the surface, so that the decimation is not stopped by its guards.
void tangential_smooth(Mesh& m, int rounds) {
  std::vector<std::vector<int>> ring(m.num_vertices());
  for (const Tri& t : m.faces)
    for (int k = 0; k < 3; ++k) ring[t[k]].push_back(t[(k + 1) % 3]);
  for (int r = 0; r < rounds; ++r) {
    const std::vector<Vec3> n = vertex_normals(m.points, m.faces);
    std::vector<Vec3> next = m.points;
    for (int v = 0; v < m.num_vertices(); ++v) {
      Vec3 c;
      for (int w : ring[v]) c += m.points[w];
      Vec3 d = (c / static_cast<double>(ring[v].size()) - m.points[v]) * 0.5;
      d -= n[v] * dot(d, n[v]);
      next[v] += d;
    }
    m.points.swap(next);
  }
}

thread_local int requested_vertices = 0;  // make_stress_shape's `vertices`, read by implicit_shape

Mesh implicit_shape(const Field& f, const Vec3& lo, const Vec3& hi, double h, int target_vertices) {
  if (requested_vertices > 0) target_vertices = requested_vertices;
  Mesh m = largest_component(polygonise(f, lo, hi, h));
  tangential_smooth(m, 4);
  if (m.num_vertices() > target_vertices) m = decimate_to(m, target_vertices);
  return m;
}

// A grid of (rows + 1) x (cols + 1) points, `wrap` closing the columns into a ring; quads split along the
// same diagonal everywhere; `skip(r, c)` leaves a quad out (a hole).
void grid_faces(Mesh& m, int base, int rows, int cols, bool wrap, const std::function<bool(int, int)>& skip) {
  const int stride = wrap ? cols : cols + 1;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      if (skip && skip(r, c)) continue;
      const int c1 = wrap ? (c + 1) % cols : c + 1;
      const int a = base + r * stride + c, b = base + r * stride + c1, d = base + (r + 1) * stride + c, e = base + (r + 1) * stride + c1;
      m.faces.push_back({a, b, e});
      m.faces.push_back({a, e, d});
    }
}

// Orients every face outwards from the origin (for the shapes that are star-shaped from it).
void orient_from_origin(Mesh& m) {
  for (Tri& t : m.faces) {
    const Vec3 &a = m.points[t[0]], &b = m.points[t[1]], &c = m.points[t[2]];
    if (dot(cross(b - a, c - a), a + b + c) < 0) std::swap(t[1], t[2]);
  }
}

// ---- the shapes ----

Mesh quadruped() {  // a camel: a body and two humps on four long thin legs, a long neck, a head and a thin tail
  const Field f = [](const Vec3& p) {
    double d = ellipsoid(p, {0, 0.9, 0}, {0.6, 0.27, 0.24});
    d = smin(d, sphere(p, {-0.18, 1.12, 0}, 0.15), 0.12);
    d = smin(d, sphere(p, {0.22, 1.1, 0}, 0.13), 0.12);
    for (double sx : {-1.0, 1.0})
      for (double sz : {-1.0, 1.0})
        d = smin(d, round_cone(p, {sx * 0.4, 0.78, sz * 0.13}, {sx * 0.46, 0.02, sz * 0.16}, 0.04, 0.022), 0.04);
    d = smin(d, round_cone(p, {0.5, 0.95, 0}, {0.86, 1.45, 0}, 0.07, 0.04), 0.06);
    d = smin(d, ellipsoid(p, {0.98, 1.48, 0}, {0.16, 0.065, 0.07}), 0.05);
    d = smin(d, round_cone(p, {-0.58, 0.92, 0}, {-0.74, 0.55, 0}, 0.022, 0.011), 0.02);
    return d;
  };
  return implicit_shape(f, {-0.9, -0.05, -0.35}, {1.25, 1.65, 0.35}, 0.0095, 10000);
}

Mesh hand() {  // a hand and forearm: four fingers of two bent segments close together, a thumb
  const Field f = [](const Vec3& p) {
    double d = rounded_box(p, {0.38, 0.42, 0.09}, 0.07);
    d = smin(d, round_cone(p, {0, -0.4, 0}, {0, -1.3, 0}, 0.16, 0.2), 0.1);
    const double xs[4] = {-0.28, -0.095, 0.095, 0.28}, len[4] = {0.5, 0.62, 0.58, 0.42};
    for (int i = 0; i < 4; ++i) {
      const Vec3 a{xs[i], 0.38, 0}, b{xs[i] * 1.08, 0.38 + len[i] * 0.55, 0.04};
      const Vec3 c{xs[i] * 1.12, 0.38 + len[i], 0.16};
      d = smin(d, capsule(p, a, b, 0.05), 0.03);
      d = smin(d, round_cone(p, b, c, 0.05, 0.04), 0.02);
    }
    d = smin(d, round_cone(p, {0.36, -0.15, 0.02}, {0.62, 0.18, 0.12}, 0.07, 0.055), 0.05);
    d = smin(d, round_cone(p, {0.62, 0.18, 0.12}, {0.74, 0.42, 0.2}, 0.055, 0.045), 0.02);
    return d;
  };
  return implicit_shape(f, {-0.55, -1.35, -0.35}, {0.85, 1.15, 0.4}, 0.013, 12000);
}

Mesh figure() {  // a standing figure: thin arms hanging close to the body, legs slightly apart, neck and head
  const Field f = [](const Vec3& p) {
    double d = round_cone(p, {0, 0.95, 0}, {0, 1.45, 0}, 0.13, 0.16);            // trunk
    d = smin(d, sphere(p, {0, 1.78, 0}, 0.12), 0.05);                           // head
    d = smin(d, capsule(p, {0, 1.55, 0}, {0, 1.68, 0}, 0.045), 0.04);            // neck
    for (double s : {-1.0, 1.0}) {
      d = smin(d, round_cone(p, {s * 0.2, 1.47, 0}, {s * 0.27, 1.12, 0.02}, 0.045, 0.035), 0.04);     // upper arm
      d = smin(d, round_cone(p, {s * 0.27, 1.12, 0.02}, {s * 0.3, 0.8, 0.06}, 0.035, 0.026), 0.02);   // forearm
      d = smin(d, ellipsoid(p, {s * 0.305, 0.72, 0.07}, {0.02, 0.07, 0.035}), 0.02);                 // flat hand
      d = smin(d, round_cone(p, {s * 0.09, 0.92, 0}, {s * 0.12, 0.48, 0.01}, 0.075, 0.055), 0.04);    // thigh
      d = smin(d, round_cone(p, {s * 0.12, 0.48, 0.01}, {s * 0.13, 0.06, -0.01}, 0.055, 0.035), 0.02); // shin
      d = smin(d, ellipsoid(p, {s * 0.13, 0.03, 0.06}, {0.04, 0.03, 0.1}), 0.03);                     // foot
    }
    return d;
  };
  return implicit_shape(f, {-0.42, -0.05, -0.2}, {0.42, 1.95, 0.22}, 0.008, 12000);
}

Mesh spikes() {  // a ball with fourteen long spikes (the six axes and the eight diagonals), tips of radius 0.012
  const Field f = [](const Vec3& p) {
    double d = sphere(p, {0, 0, 0}, 0.45);
    for (int i = 0; i < 14; ++i) {
      Vec3 dir;
      if (i < 6) dir = Vec3{i / 2 == 0 ? 1.0 : 0.0, i / 2 == 1 ? 1.0 : 0.0, i / 2 == 2 ? 1.0 : 0.0} * (i % 2 ? -1.0 : 1.0);
      else dir = normalized(Vec3{(i - 6) & 1 ? -1.0 : 1.0, (i - 6) & 2 ? -1.0 : 1.0, (i - 6) & 4 ? -1.0 : 1.0});
      d = smin(d, round_cone(p, dir * 0.3, dir * 1.2, 0.13, 0.012), 0.06);
    }
    return d;
  };
  return implicit_shape(f, {-1.25, -1.25, -1.25}, {1.25, 1.25, 1.25}, 0.016, 9000);
}

Mesh genus5() {  // a rounded plate with five round holes in two rows
  const Field f = [](const Vec3& p) {
    double d = rounded_box(p, {1.0, 0.62, 0.12}, 0.1);
    const double holes[5][2] = {{-0.62, 0.25}, {0, 0.25}, {0.62, 0.25}, {-0.31, -0.26}, {0.31, -0.26}};
    for (const auto& c : holes) {
      const double hole = std::hypot(p.x - c[0], p.y - c[1]) - 0.16;
      d = -smin(-d, hole, 0.05);  // smooth subtraction
    }
    return d;
  };
  return implicit_shape(f, {-1.1, -0.72, -0.2}, {1.1, 0.72, 0.2}, 0.016, 8000);
}

Mesh creases() {  // a five-pointed star prism: ten vertical creases, two rims, convex and concave corners
  constexpr int kPoints = 5, kPerEdge = 12, kRows = 8, kRings = 10;
  constexpr double kOuter = 1.0, kInner = 0.42, kHalfHeight = 0.22;
  std::vector<Vec3> outline;
  for (int e = 0; e < 2 * kPoints; ++e) {
    const double a0 = kPi / 2 + e * kPi / kPoints, a1 = a0 + kPi / kPoints;
    const double r0 = e % 2 ? kInner : kOuter, r1 = e % 2 ? kOuter : kInner;
    const Vec3 p0{r0 * std::cos(a0), r0 * std::sin(a0), 0}, p1{r1 * std::cos(a1), r1 * std::sin(a1), 0};
    for (int s = 0; s < kPerEdge; ++s) outline.push_back(p0 + (p1 - p0) * (static_cast<double>(s) / kPerEdge));
  }
  const int n = static_cast<int>(outline.size());
  Mesh m;
  // Walls: rows 0..kRows from the bottom rim to the top rim.
  for (int r = 0; r <= kRows; ++r)
    for (const Vec3& o : outline) m.points.push_back({o.x, o.y, -kHalfHeight + 2 * kHalfHeight * r / kRows});
  grid_faces(m, 0, kRows, n, true, nullptr);
  // Caps: rings kRings-1 .. 1 scaled towards the centre, then the centre; ring kRings is the rim.
  for (int side = 0; side < 2; ++side) {
    const double z = side ? kHalfHeight : -kHalfHeight;
    const int rim = side ? kRows * n : 0;
    std::vector<int> ring_start(kRings + 1);
    ring_start[kRings] = rim;
    for (int k = kRings - 1; k >= 1; --k) {
      ring_start[k] = m.num_vertices();
      const double s = static_cast<double>(k) / kRings;
      for (const Vec3& o : outline) m.points.push_back({o.x * s, o.y * s, z});
    }
    const int centre = m.num_vertices();
    m.points.push_back({0, 0, z});
    for (int k = kRings; k >= 2; --k)
      for (int c = 0; c < n; ++c) {
        const int a = ring_start[k] + c, b = ring_start[k] + (c + 1) % n, d = ring_start[k - 1] + c, e = ring_start[k - 1] + (c + 1) % n;
        m.faces.push_back({a, b, e});
        m.faces.push_back({a, e, d});
      }
    for (int c = 0; c < n; ++c) m.faces.push_back({ring_start[1] + c, ring_start[1] + (c + 1) % n, centre});
  }
  orient_from_origin(m);  // the prism is star-shaped from its centre: every face sees the origin behind it
  return m;
}

Mesh open_tube() {  // a half-torus tube, open at both ends, with two windows cut in its side: four boundary loops
  constexpr int kAround = 64, kAlong = 96;
  constexpr double kBend = 1.0, kRadius = 0.25;
  Mesh m;
  for (int r = 0; r <= kAlong; ++r) {
    const double u = kPi * r / kAlong;
    const Vec3 c{kBend * std::cos(u), kBend * std::sin(u), 0}, out{std::cos(u), std::sin(u), 0};
    for (int a = 0; a < kAround; ++a) {
      const double v = 2 * kPi * a / kAround;
      m.points.push_back(c + out * (kRadius * std::cos(v)) + Vec3{0, 0, kRadius * std::sin(v)});
    }
  }
  grid_faces(m, 0, kAlong, kAround, true, [](int r, int c) {
    return (r >= 22 && r < 36 && c >= 8 && c < 20) || (r >= 58 && r < 70 && c >= 36 && c < 50);
  });
  // Outwards: away from the tube's centre line.
  for (Tri& t : m.faces) {
    const Vec3 &a = m.points[t[0]], &b = m.points[t[1]], &c = m.points[t[2]];
    const Vec3 g = (a + b + c) / 3.0;
    const double u = std::atan2(g.y, g.x);
    const Vec3 centre{kBend * std::cos(u), kBend * std::sin(u), 0};
    if (dot(cross(b - a, c - a), g - centre) < 0) std::swap(t[1], t[2]);
  }
  return largest_component(m);  // drops the vertices inside the windows
}

Mesh slivers() {  // a 4:1:1 ellipsoid cut into 10 bands along its long axis and 360 sectors: aspect ~50, polar fans
  constexpr int kBands = 10, kSectors = 360;
  Mesh m;
  m.points.push_back({-1, 0, 0});
  for (int b = 1; b < kBands; ++b) {
    const double t = kPi * b / kBands;
    for (int s = 0; s < kSectors; ++s) {
      const double a = 2 * kPi * s / kSectors;
      m.points.push_back({-std::cos(t), 0.25 * std::sin(t) * std::cos(a), 0.25 * std::sin(t) * std::sin(a)});
    }
  }
  m.points.push_back({1, 0, 0});
  const int last = m.num_vertices() - 1;
  for (int s = 0; s < kSectors; ++s) m.faces.push_back({0, 1 + s, 1 + (s + 1) % kSectors});
  grid_faces(m, 1, kBands - 2, kSectors, true, nullptr);
  const int top = 1 + (kBands - 2) * kSectors;
  for (int s = 0; s < kSectors; ++s) m.faces.push_back({top + s, last, top + (s + 1) % kSectors});
  orient_from_origin(m);
  return m;
}

Mesh density() {  // a cube-sphere whose grid spacing grows 10x from one corner to the other: density 100x
  constexpr int n = 56;
  auto warp = [](int i) { return 2 * (std::pow(10.0, static_cast<double>(i) / n) - 1) / 9 - 1; };
  Mesh m;
  std::unordered_map<int, int> index;
  auto vertex = [&](int i, int j, int k) {
    const int key = (i * (n + 1) + j) * (n + 1) + k;
    const auto [it, fresh] = index.try_emplace(key, m.num_vertices());
    if (fresh) m.points.push_back(normalized(Vec3{warp(i), warp(j), warp(k)}));
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {0, n})
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
          auto at = [&](int u, int v) {
            int c[3];
            c[axis] = side, c[(axis + 1) % 3] = u, c[(axis + 2) % 3] = v;
            return vertex(c[0], c[1], c[2]);
          };
          const int p = at(a, b), q = at(a + 1, b), r = at(a + 1, b + 1), s = at(a, b + 1);
          m.faces.push_back({p, q, r});
          m.faces.push_back({p, r, s});
        }
  orient_from_origin(m);
  return m;
}

}  // namespace

const std::vector<StressShape>& stress_shapes() {
  static const std::vector<StressShape> shapes = {
      {"quadruped", "thin legs, neck and tail (a camel)", false},
      {"hand", "thin fingers close together (held out)", true},
      {"figure", "a standing figure: thin arms close to the body (held out)", true},
      {"spikes", "fourteen long spikes", false},
      {"creases", "sharp creases and concave corners (a star prism)", false},
      {"genus5", "genus 5 (a plate with five holes)", true},
      {"open_tube", "open, four boundary loops", false},
      {"slivers", "long slivers, aspect ~50, polar fans (held out)", true},
      {"density", "vertex density varying 100x", false},
  };
  return shapes;
}

Mesh make_stress_shape(const std::string& name, int vertices) {
  static const std::unordered_map<std::string, Mesh (*)()> makers = {
      {"quadruped", quadruped}, {"hand", hand}, {"figure", figure},           {"spikes", spikes},   {"creases", creases},
      {"genus5", genus5},       {"open_tube", open_tube}, {"slivers", slivers}, {"density", density}};
  const auto it = makers.find(name);
  if (it == makers.end()) {
    std::string known;
    for (const StressShape& s : stress_shapes()) known += (known.empty() ? "" : ", ") + s.name;
    throw InvalidParameter("unknown stress shape '" + name + "' (known: " + known + ")");
  }
  requested_vertices = vertices;
  Mesh m = it->second();
  requested_vertices = 0;
  normalize_to_unit_sphere(m);
  validate_mesh(m, name);
  return m;
}

}  // namespace hwm
