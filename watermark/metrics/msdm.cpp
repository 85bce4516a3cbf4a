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

// Outgoing half-edges per vertex (CSR), for the neighbourhood walks.
struct Walker {
  const Mesh& mesh;
  Topology topo;
  std::vector<int> first, hes;
  std::vector<int> mark, stack;

  explicit Walker(const Mesh& m) : mesh(m) {
    topo.build(m.faces, m.num_vertices(), false);
    const int nh = 3 * m.num_faces();
    first.assign(m.points.size() + 1, 0);
    hes.resize(nh);
    for (int h = 0; h < nh; ++h) ++first[topo.from(h) + 1];
    for (size_t v = 0; v < m.points.size(); ++v) first[v + 1] += first[v];
    std::vector<int> fill(first.begin(), first.end() - 1);
    for (int h = 0; h < nh; ++h) hes[fill[topo.from(h)]++] = h;
    mark.assign(m.points.size(), -1);
  }

  // The neighbourhood of v within radius r as MEPP walks it (its curvature and MSDM components): from v,
  // every outgoing edge; from a vertex reached, the edges that lead away from v (dot(V, P - O) > 0). An edge
  // that leaves the sphere is clipped at it and ends the walk there; one that stays inside reaches its end
  // vertex, walked in turn. edge(h, clipped vector V, clipped?, kept fraction) is called for each edge.
  template <class F>
  void walk(int v, double r, F&& edge) {
    const auto& p = mesh.points;
    const Vec3 o = p[v];
    stack.clear();
    stack.push_back(v);
    mark[v] = v;
    for (size_t i = 0; i < stack.size(); ++i) {
      const int u = stack[i];
      for (int k = first[u]; k < first[u + 1]; ++k) {
        const int h = hes[k], w = topo.to(h);
        Vec3 d = p[w] - p[u];
        if (u != v && !(dot(d, p[u] - o) > 0)) continue;
        const double full = norm(d);
        bool clipped = false;
        if (norm2(p[w] - o) > r * r) {
          // |p_u + t d - o| = r, the root in [0, 1].
          const Vec3 m = p[u] - o;
          const double a = norm2(d), b = 2 * dot(m, d), c = norm2(m) - r * r;
          const double t = std::clamp((-b + std::sqrt(std::max(b * b - 4 * a * c, 0.0))) / (2 * a), 0.0, 1.0);
          d = d * t;
          clipped = true;
        } else if (mark[w] != v) {
          mark[w] = v;
          stack.push_back(w);
        }
        edge(h, d, clipped, full > 0 ? norm(d) / full : 0.0);
      }
    }
  }
  // Vertices reached by the last walk (the centre first).
  const std::vector<int>& reached() const { return stack; }
};

std::vector<double> curvature_with(Walker& wk, double radius) {
  const Mesh& mesh = wk.mesh;
  const Topology& topo = wk.topo;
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
    beta[h] = std::atan2(dot(cross(n1, n2), e), dot(n1, n2));
  }
  std::vector<double> curv(mesh.points.size(), 0.0);
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    Mat3 t{};
    wk.walk(v, radius, [&](int h, const Vec3& d, bool, double) {
      const double len = norm(d), b = beta[h];
      if (len <= 0 || b == 0) return;
      const Vec3 e = d / len;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) t[i][j] += b * len * e[i] * e[j];
    });
    // The eigenvalue of smallest magnitude belongs to the normal; the other two are the principal curvatures
    // (up to the area normalisation, a constant that MSDM's ratios cancel).
    std::array<double, 3> ev = symmetric_eigenvalues(t);
    std::sort(ev.begin(), ev.end(), [](double x, double y) { return std::abs(x) < std::abs(y); });
    curv[v] = (std::abs(ev[1]) + std::abs(ev[2])) / 2;
  }
  return curv;
}

}  // namespace

std::vector<double> normal_cycle_curvature(const Mesh& mesh, double radius) {
  Walker wk(mesh);
  return curvature_with(wk, radius);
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
  Walker wa(a), wb(b);
  const std::vector<double> ka = curvature_with(wa, o.curvature_radius * side);
  const std::vector<double> kb = curvature_with(wb, o.curvature_radius * side);
  const double h = o.window * side, sigma = o.sigma * side;
  MsdmResult r;
  r.local.resize(a.points.size());
  double sum = 0;
  // Window samples: the vertices the walk reaches and the points where it leaves the sphere, there with
  // the curvatures interpolated along the edge (MEPP's MSDM).
  std::vector<double> x, y, d2;
  for (int v = 0; v < a.num_vertices(); ++v) {
    x.clear();
    y.clear();
    d2.clear();
    wa.walk(v, h, [&](int he, const Vec3& d, bool clipped, double t) {
      if (!clipped) return;
      const int u = wa.topo.from(he), w = wa.topo.to(he);
      x.push_back(ka[u] * (1 - t) + ka[w] * t);
      y.push_back(kb[u] * (1 - t) + kb[w] * t);
      d2.push_back(norm2(a.points[u] + d - a.points[v]));
    });
    for (int u : wa.reached()) {
      x.push_back(ka[u]);
      y.push_back(kb[u]);
      d2.push_back(norm2(a.points[u] - a.points[v]));
    }
    double sw = 0, mx = 0, my = 0;
    bool same = true;  // identical curvatures: exactly 0, not the rounding residue of S
    std::vector<double> w(x.size());
    for (size_t i = 0; i < x.size(); ++i) {
      same = same && x[i] == y[i];
      w[i] = std::exp(-d2[i] / (2 * sigma * sigma));
      sw += w[i];
      mx += w[i] * x[i];
      my += w[i] * y[i];
    }
    mx /= sw, my /= sw;
    double vx = 0, vy = 0, cxy = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      const double dx = x[i] - mx, dy = y[i] - my;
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
