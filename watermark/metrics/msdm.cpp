#include "metrics/msdm.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"
#include "core/topology.h"
#include "metrics/closest_point.h"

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
  Topology::Outgoing out;
  std::vector<int> mark, stack;

  explicit Walker(const Mesh& m) : mesh(m) {
    topo.build(m.faces, m.num_vertices(), false);
    out = topo.outgoing();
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
      for (int k = out.offset[u]; k < out.offset[u + 1]; ++k) {
        const int h = out.halfedge[k], w = topo.to(h);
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

// Per-vertex curvature, times `scale`.
std::vector<double> curvature_with(Walker& wk, double radius, double scale = 1) {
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
  const double ball_area = M_PI * radius * radius;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    Mat3 t{};
    wk.walk(v, radius, [&](int h, const Vec3& d, bool, double) {
      const double len = norm(d), b = beta[h];
      if (len <= 0 || b == 0) return;
      const Vec3 e = d / len;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) t[i][j] += b * len * e[i] * e[j];
    });
    // The eigenvalue of smallest magnitude belongs to the normal; the other two, divided by the ball's area
    // pi r^2, are the principal curvatures.
    std::array<double, 3> ev = symmetric_eigenvalues(t);
    std::sort(ev.begin(), ev.end(), [](double x, double y) { return std::abs(x) < std::abs(y); });
    curv[v] = (std::abs(ev[1]) + std::abs(ev[2])) / 2 / ball_area * scale;
  }
  return curv;
}

}  // namespace

std::vector<double> normal_cycle_curvature(const Mesh& mesh, double radius) {
  Walker wk(mesh);
  return curvature_with(wk, radius);
}

namespace {

Mesh as_read_by_mepp(const Mesh& m, bool float_coordinates) {
  Mesh r = m;
  if (float_coordinates)
    for (Vec3& p : r.points) p = {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)};
  return r;
}

double largest_side(const Mesh& m) {
  const BoundingBox bb = bounding_box(m.points);
  const Vec3 ext = bb.max - bb.min;
  return std::max({ext.x, ext.y, ext.z});
}

// Local distortion at vertex v of the walker's mesh between curvature fields kx (of that mesh) and ky (the
// other mesh's, per vertex of this one): Gaussian-weighted statistics over the window walked to radius h,
// its samples the vertices reached and the points where it leaves the sphere, there with the curvatures
// interpolated along the edge (MEPP's MSDM and MSDM2). Returns (w_l L^a + w_c C^a + w_s S^a)^(1/a),
// a = o.combination_exponent.
class LocalWindow {
 public:
  LocalWindow(Walker& wk, const std::vector<double>& kx, const std::vector<double>& ky, double h, double sigma,
              const MsdmOptions& o)
      : wk_(wk), kx_(kx), ky_(ky), h_(h), sigma_(sigma), o_(o) {}

  double at(int v) {
    const auto& p = wk_.mesh.points;
    x_.clear();
    y_.clear();
    d2_.clear();
    wk_.walk(v, h_, [&](int he, const Vec3& d, bool clipped, double t) {
      if (!clipped) return;
      const int u = wk_.topo.from(he), w = wk_.topo.to(he);
      x_.push_back(kx_[u] * (1 - t) + kx_[w] * t);
      y_.push_back(ky_[u] * (1 - t) + ky_[w] * t);
      d2_.push_back(norm2(p[u] + d - p[v]));
    });
    for (int u : wk_.reached()) {
      x_.push_back(kx_[u]);
      y_.push_back(ky_[u]);
      d2_.push_back(norm2(p[u] - p[v]));
    }
    double sw = 0, mx = 0, my = 0;
    bool same = true;  // identical curvatures: exactly 0, not the rounding residue of S
    w_.resize(x_.size());
    for (size_t i = 0; i < x_.size(); ++i) {
      same = same && x_[i] == y_[i];
      w_[i] = std::exp(-d2_[i] / (2 * sigma_ * sigma_));
      sw += w_[i];
      mx += w_[i] * x_[i];
      my += w_[i] * y_[i];
    }
    if (same) return 0.0;
    mx /= sw, my /= sw;
    double vx = 0, vy = 0, cxy = 0;
    for (size_t i = 0; i < x_.size(); ++i) {
      const double dx = x_[i] - mx, dy = y_[i] - my;
      vx += w_[i] * dx * dx;
      vy += w_[i] * dy * dy;
      cxy += w_[i] * dx * dy;
    }
    const double sx = std::sqrt(vx / sw), sy = std::sqrt(vy / sw), sxy = cxy / sw;
    const double k = o_.stabiliser;
    const double L = std::max(mx, my) + k > 0 ? std::abs(mx - my) / (std::max(mx, my) + k) : 0;
    const double C = std::max(sx, sy) + k > 0 ? std::abs(sx - sy) / (std::max(sx, sy) + k) : 0;
    const double S = sx * sy + k > 0 ? std::abs(sx * sy - sxy) / (sx * sy + k) : 0;
    const double a = o_.combination_exponent;
    return std::pow(o_.weight_l * std::pow(L, a) + o_.weight_c * std::pow(C, a) + o_.weight_s * std::pow(S, a), 1 / a);
  }

 private:
  Walker& wk_;
  const std::vector<double>&kx_, &ky_;
  double h_, sigma_;
  const MsdmOptions o_;
  std::vector<double> x_, y_, d2_, w_;
};

double minkowski(const std::vector<double>& local, double e) {
  double sum = 0;
  for (double l : local) sum += std::pow(l, e);
  return std::pow(sum / std::max<size_t>(1, local.size()), 1 / e);
}

// The curvature radius of each MSDM2 scale.
std::vector<double> msdm2_radii(double side, const Msdm2Options& o) {
  std::vector<double> r(o.scales);
  for (int s = 0; s < o.scales; ++s) r[s] = (o.curvature_radius + s * o.radius_step) * side;
  return r;
}

// One direction of MSDM2: windows on `test` (walked by wt), `ref`'s curvature matched to each test vertex
// through its closest point on ref (barycentric interpolation of the face's vertex curvatures); local values
// averaged over the scales, then the Minkowski mean over test's vertices. kref / ktest: per scale, each
// mesh's curvature (computed once for both directions).
double msdm2_one_way(const Mesh& ref, const std::vector<std::vector<double>>& kref, Walker& wt,
                     const std::vector<std::vector<double>>& ktest, const std::vector<double>& radii,
                     const Msdm2Options& o, std::vector<double>& local) {
  const Mesh& test = wt.mesh;
  const TriangleBvh bvh(ref);
  std::vector<int> face(test.points.size());
  std::vector<std::array<double, 3>> bary(test.points.size());
  int hint = 0;
  for (size_t v = 0; v < test.points.size(); ++v) {
    const ClosestHit hit = bvh.closest_from(test.points[v], hint);
    hint = hit.face;
    face[v] = hit.face;
    const Tri& t = ref.faces[hit.face];
    bary[v] = barycentric(hit.point, ref.points[t[0]], ref.points[t[1]], ref.points[t[2]]);
  }
  local.assign(test.points.size(), 0.0);
  std::vector<double> matched(test.points.size());
  for (int s = 0; s < o.scales; ++s) {
    const std::vector<double>& kr = kref[s];
    for (size_t v = 0; v < test.points.size(); ++v) {
      const Tri& t = ref.faces[face[v]];
      matched[v] = bary[v][0] * kr[t[0]] + bary[v][1] * kr[t[1]] + bary[v][2] * kr[t[2]];
    }
    const double rc = radii[s];
    MsdmOptions combine = o.msdm;
    combine.combination_exponent = o.combination_exponent;
    LocalWindow win(wt, ktest[s], matched, o.window_factor * rc, o.sigma_factor * o.window_factor * rc, combine);
    for (int v = 0; v < test.num_vertices(); ++v) local[v] += win.at(v) / o.scales;
  }
  return minkowski(local, o.msdm.exponent);
}

}  // namespace

MsdmResult msdm(const Mesh& a_in, const Mesh& b_in, const MsdmOptions& o) {
  if (a_in.points.size() != b_in.points.size() || a_in.faces != b_in.faces)
    throw ParameterError("MSDM needs two meshes with the same connectivity");
  const Mesh a = as_read_by_mepp(a_in, o.float_coordinates), b = as_read_by_mepp(b_in, o.float_coordinates);
  const double side = largest_side(a);
  Walker wa(a), wb(b);
  // Curvatures times L, without unit, so that the stabiliser K means the same whatever the mesh's size (K = 1
  // on this scale is what reproduces MEPP's values, docs/metrics.md); the same for MSDM2.
  const std::vector<double> ka = curvature_with(wa, o.curvature_radius * side, side);
  const std::vector<double> kb = curvature_with(wb, o.curvature_radius * side, side);
  LocalWindow win(wa, ka, kb, o.window * side, o.sigma * side, o);
  MsdmResult r;
  r.local.resize(a.points.size());
  for (int v = 0; v < a.num_vertices(); ++v) r.local[v] = win.at(v);
  r.msdm = minkowski(r.local, o.exponent);
  return r;
}

Msdm2Result msdm2(const Mesh& original_in, const Mesh& degraded_in, const Msdm2Options& o) {
  if (original_in.faces.empty() || degraded_in.faces.empty()) throw ParameterError("MSDM2 needs two non-empty meshes");
  const Mesh a = as_read_by_mepp(original_in, o.msdm.float_coordinates);
  const Mesh b = as_read_by_mepp(degraded_in, o.msdm.float_coordinates);
  const double side = largest_side(a);
  const std::vector<double> radii = msdm2_radii(side, o);
  Walker wa(a), wb(b);
  std::vector<std::vector<double>> ka, kb;
  for (double rc : radii) {
    ka.push_back(curvature_with(wa, rc, side));
    kb.push_back(curvature_with(wb, rc, side));
  }
  Msdm2Result r;
  r.original_to_degraded = msdm2_one_way(a, ka, wb, kb, radii, o, r.local_degraded);
  r.degraded_to_original = msdm2_one_way(b, kb, wa, ka, radii, o, r.local_original);
  r.msdm2 = (r.original_to_degraded + r.degraded_to_original) / 2;
  return r;
}

}  // namespace hwm
