#include "metrics/msdm.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"
#include "core/topology.h"

namespace hwm {

namespace {

using Mat3 = std::array<std::array<double, 3>, 3>;

// Eigenvalues of a symmetric 3x3 matrix (Smith 1961, trigonometric form), sorted ascending.
std::array<double, 3> symmetric_eigenvalues(const Mat3& a) {
  const double p1 = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
  if (p1 == 0) {
    std::array<double, 3> e{a[0][0], a[1][1], a[2][2]};
    std::sort(e.begin(), e.end());
    return e;
  }
  const double q = (a[0][0] + a[1][1] + a[2][2]) / 3;
  const double p2 = (a[0][0] - q) * (a[0][0] - q) + (a[1][1] - q) * (a[1][1] - q) + (a[2][2] - q) * (a[2][2] - q) + 2 * p1;
  const double p = std::sqrt(p2 / 6);
  Mat3 b;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) b[i][j] = (a[i][j] - (i == j ? q : 0)) / p;
  const double det = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1]) - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0]) +
                     b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
  const double r = std::clamp(det / 2, -1.0, 1.0);
  const double phi = std::acos(r) / 3;
  const double e1 = q + 2 * p * std::cos(phi);
  const double e3 = q + 2 * p * std::cos(phi + 2 * M_PI / 3);
  std::array<double, 3> e{e3, 3 * q - e1 - e3, e1};
  std::sort(e.begin(), e.end());
  return e;
}

// Length of the part of segment [p, q] inside the ball (c, r), p inside.
double clipped_length(const Vec3& c, double r, const Vec3& p, const Vec3& q) {
  const Vec3 d = q - p;
  const double len = norm(d);
  if (norm2(q - c) <= r * r) return len;
  // |p + t d - c|^2 = r^2, the root in [0, 1].
  const Vec3 m = p - c;
  const double A = norm2(d), B = 2 * dot(m, d), C = norm2(m) - r * r;
  const double disc = std::max(B * B - 4 * A * C, 0.0);
  const double t = (-B + std::sqrt(disc)) / (2 * A);
  return std::clamp(t, 0.0, 1.0) * len;
}

// The vertices of the connected part of the ball (points[v], r), found by a breadth-first walk from v.
void ball(const Topology::Rings& rings, const std::vector<Vec3>& points, int v, double r, std::vector<int>& out,
          std::vector<int>& mark, int stamp) {
  out.clear();
  out.push_back(v);
  mark[v] = stamp;
  const Vec3 c = points[v];
  for (size_t i = 0; i < out.size(); ++i) {
    const int u = out[i];
    for (int k = rings.offset[u]; k < rings.offset[u + 1]; ++k) {
      const int w = rings.vertex[k];
      if (mark[w] == stamp || norm2(points[w] - c) > r * r) continue;
      mark[w] = stamp;
      out.push_back(w);
    }
  }
}

}  // namespace

std::vector<double> normal_cycle_curvature(const Mesh& mesh, double radius) {
  Topology topo;
  topo.build(mesh.faces, mesh.num_vertices(), false);
  const Topology::Rings rings = topo.rings();
  const int nf = mesh.num_faces();
  std::vector<Vec3> fn(nf);
  for (int f = 0; f < nf; ++f) {
    const Tri& t = mesh.faces[f];
    fn[f] = normalized(cross(mesh.points[t[1]] - mesh.points[t[0]], mesh.points[t[2]] - mesh.points[t[0]]));
  }
  // Signed dihedral angle per half-edge (0 on the boundary): positive where the surface is convex.
  std::vector<double> beta(3 * static_cast<size_t>(nf), 0.0);
  for (int h = 0; h < 3 * nf; ++h) {
    const int o = topo.opp(h);
    if (o < 0) continue;
    const Vec3 n1 = fn[Topology::face_of(h)], n2 = fn[Topology::face_of(o)];
    const Vec3 e = normalized(mesh.points[topo.to(h)] - mesh.points[topo.from(h)]);
    const double s = dot(cross(n1, n2), e), c = dot(n1, n2);
    beta[h] = std::atan2(s, c);
  }
  // Outgoing half-edges per vertex (every half-edge h leaves from(h)).
  std::vector<int> first(mesh.points.size() + 1, 0), hes(3 * static_cast<size_t>(nf));
  for (int h = 0; h < 3 * nf; ++h) ++first[topo.from(h) + 1];
  for (size_t v = 0; v < mesh.points.size(); ++v) first[v + 1] += first[v];
  std::vector<int> fill(first.begin(), first.end() - 1);
  for (int h = 0; h < 3 * nf; ++h) hes[fill[topo.from(h)]++] = h;

  std::vector<double> curv(mesh.points.size(), 0.0);
  std::vector<int> nb, mark(mesh.points.size(), -1);
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    ball(rings, mesh.points, v, radius, nb, mark, v);
    Mat3 t{};
    const Vec3 c = mesh.points[v];
    for (int u : nb) {
      for (int k = first[u]; k < first[u + 1]; ++k) {
        const int h = hes[k];
        const int w = topo.to(h);
        const int o = topo.opp(h);
        // Each edge once: from the endpoint inside; when both are inside, from the half-edge with h < opp.
        if (mark[w] == v && o >= 0 && o < h) continue;
        if (o < 0 && mark[w] == v) {
          // boundary edge inside the ball: beta is 0, nothing to add
          continue;
        }
        const Vec3 p = mesh.points[u], q = mesh.points[w];
        const double len = mark[w] == v ? norm(q - p) : clipped_length(c, radius, p, q);
        const double b = o >= 0 ? beta[h] : 0.0;
        if (len <= 0 || b == 0) continue;
        const Vec3 e = normalized(q - p);
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) t[i][j] += b * len * e[i] * e[j];
      }
    }
    // The eigenvalue of smallest magnitude belongs to the normal; the other two are the principal curvatures
    // (up to the ball-area normalisation, a constant that MSDM's ratios cancel).
    std::array<double, 3> ev = symmetric_eigenvalues(t);
    std::sort(ev.begin(), ev.end(), [](double x, double y) { return std::abs(x) < std::abs(y); });
    curv[v] = (std::abs(ev[1]) + std::abs(ev[2])) / 2;
  }
  return curv;
}

MsdmResult msdm(const Mesh& a_in, const Mesh& b_in, const MsdmOptions& o) {
  if (a_in.points.size() != b_in.points.size() || a_in.faces != b_in.faces)
    throw ParameterError("MSDM needs two meshes with the same connectivity");
  Mesh a = a_in, b = b_in;
  if (o.float_coordinates) {
    for (Vec3& p : a.points) p = {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)};
    for (Vec3& p : b.points) p = {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)};
  }
  const BoundingBox bb = bounding_box(a.points);
  const Vec3 ext = bb.max - bb.min;
  const double side = std::max({ext.x, ext.y, ext.z});
  const std::vector<double> ka = normal_cycle_curvature(a, o.curvature_radius * side);
  const std::vector<double> kb = normal_cycle_curvature(b, o.curvature_radius * side);
  Topology topo;
  topo.build(a.faces, a.num_vertices(), false);
  const Topology::Rings rings = topo.rings();
  const double h = o.window * side, sigma = o.sigma * side;
  MsdmResult r;
  r.local.resize(a.points.size());
  std::vector<int> nb, mark(a.points.size(), -1);
  double sum = 0;
  for (int v = 0; v < a.num_vertices(); ++v) {
    ball(rings, a.points, v, h, nb, mark, v);
    double sw = 0, mx = 0, my = 0;
    bool same = true;  // identical curvatures: exactly 0, not the rounding residue of S
    std::vector<double> w(nb.size());
    for (size_t i = 0; i < nb.size(); ++i) {
      same = same && ka[nb[i]] == kb[nb[i]];
      const double d2 = norm2(a.points[nb[i]] - a.points[v]);
      w[i] = std::exp(-d2 / (2 * sigma * sigma));
      sw += w[i];
      mx += w[i] * ka[nb[i]];
      my += w[i] * kb[nb[i]];
    }
    mx /= sw, my /= sw;
    double vx = 0, vy = 0, cxy = 0;
    for (size_t i = 0; i < nb.size(); ++i) {
      const double dx = ka[nb[i]] - mx, dy = kb[nb[i]] - my;
      vx += w[i] * dx * dx;
      vy += w[i] * dy * dy;
      cxy += w[i] * dx * dy;
    }
    const double sx = std::sqrt(vx / sw), sy = std::sqrt(vy / sw), sxy = cxy / sw;
    const double L = std::max(mx, my) > 0 ? std::abs(mx - my) / std::max(mx, my) : 0;
    const double C = std::max(sx, sy) > 0 ? std::abs(sx - sy) / std::max(sx, sy) : 0;
    const double S = sx * sy > 0 ? std::abs(sx * sy - sxy) / (sx * sy) : 0;
    const double e = o.exponent;
    const double local = same ? 0.0 : std::pow(o.weight_l * std::pow(L, e) + o.weight_c * std::pow(C, e) + o.weight_s * std::pow(S, e), 1 / e);
    r.local[v] = local;
    sum += std::pow(local, e);
  }
  r.msdm = std::pow(sum / std::max(1, a.num_vertices()), 1 / o.exponent);
  return r;
}

}  // namespace hwm
