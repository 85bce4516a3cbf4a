#include "metrics/msdm.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>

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
  const Progress* progress = nullptr;  // checked at every walk: a cancel stops a quadratic one too

  explicit Walker(const Mesh& m, const Progress* p = nullptr) : mesh(m), progress(p) {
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
    if (progress) progress->check();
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

// Each vertex's neighbours in the order MEPP meets them: a CGAL Polyhedron built by its incremental builder
// from the file circulates a vertex's incoming half-edges from the one of the last face (in file order) that
// contains it, stepping h -> opposite(next(h)), through the border where there is one. In this project's
// half-edges: start at prev(h_last) (into v), then from a half-edge y into v go to opp(next(y)), or, when
// next(y) has no opposite, to the border half-edge opposite next(y), whose successor is the half-edge into v
// on v's other boundary edge. The neighbour of an incoming half-edge is where it comes from.
struct MeppRings {
  std::vector<int> offset, vertex;

  MeppRings(const Mesh& m, const Topology& topo) {
    const int nv = m.num_vertices(), nf = m.num_faces();
    std::vector<int> last(nv, -1), boundary_in(nv, -1);
    for (int f = 0; f < nf; ++f)
      for (int i = 0; i < 3; ++i) last[m.faces[f][i]] = 3 * f + i;  // outgoing half-edge of v in its last face
    for (int h = 0; h < 3 * nf; ++h)
      if (topo.opp(h) < 0) boundary_in[topo.to(h)] = h;
    offset.assign(nv + 1, 0);
    vertex.reserve(6 * static_cast<size_t>(nv));
    for (int v = 0; v < nv; ++v) {
      offset[v] = static_cast<int>(vertex.size());
      if (last[v] < 0) continue;
      // A slot is an incoming half-edge of CGAL: ours (border = false, h into v) or a border one (border =
      // true, h ours leaving v with no opposite).
      const int start = Topology::prev(last[v]);
      int h = start;
      bool border = false;
      for (int guard = 0; guard <= 3 * nf; ++guard) {
        if (!border) {
          vertex.push_back(topo.from(h));
          const int g = Topology::next(h);
          if (topo.opp(g) >= 0) h = topo.opp(g);
          else h = g, border = true;
        } else {
          vertex.push_back(topo.to(h));
          h = boundary_in[v];
          border = false;
          if (h < 0) break;  // not a manifold boundary vertex
        }
        if (!border && h == start) break;
      }
    }
    offset[nv] = static_cast<int>(vertex.size());
  }
};

// One sample of MEPP's MSDM window: where it lies and the curvature there.
struct WindowSample {
  Vec3 point;
  double value;
};

// MEPP's MSDM window at v, radius r: a stack (last in, first out) from v; every edge of the centre, from a
// vertex reached only the edges that lead away from v; one sample per walked edge at its end, or where it
// leaves the sphere (curvature interpolated along the edge); the centre itself is no sample, and a vertex
// reached by several edges is sampled once per edge (only pushing is de-duplicated). A clipping fraction of 0
// becomes 0.01, and a zero-length edge or a negative fraction counts as clipped without shortening, as in MEPP.
// `mark` holds, per vertex, the stamp of the last walk that pushed it; `stamp` must differ from walk to walk.
void mepp_window(const Mesh& m, const MeppRings& rings, const std::vector<double>& k, int v, double r, int stamp,
                 std::vector<int>& mark, std::vector<int>& stack, std::vector<WindowSample>& out) {
  const auto& p = m.points;
  const Vec3 o = p[v];
  out.clear();
  stack.clear();
  stack.push_back(v);
  mark[v] = stamp;
  while (!stack.empty()) {
    const int u = stack.back();
    stack.pop_back();
    for (int q = rings.offset[u]; q < rings.offset[u + 1]; ++q) {
      const int w = rings.vertex[q];
      const Vec3 d = p[w] - p[u];
      if (u != v && !(dot(d, p[u] - o) > 0)) continue;
      if (norm2(p[w] - o) > r * r) {
        const Vec3 mo = p[u] - o;
        const double a = norm2(d), b = 2 * dot(mo, d), c = norm2(mo) - r * r;
        double t = a > 0 ? (-b + std::sqrt(std::max(b * b - 4 * a * c, 0.0))) / (2 * a) : -1;
        if (t == 0) t = 0.01;
        if (!(t > 0) || a == 0) t = 1;
        t = std::min(t, 1.0);
        out.push_back({p[u] + d * t, k[u] * (1 - t) + k[w] * t});
      } else {
        out.push_back({p[w], k[w]});
        if (mark[w] != stamp) {
          mark[w] = stamp;
          stack.push_back(w);
        }
      }
    }
  }
}

// Per-vertex curvature, times `scale`.
std::vector<double> curvature_with(Walker& wk, double radius, double scale = 1) {
  const Mesh& mesh = wk.mesh;
  const Topology& topo = wk.topo;
  const int nf = mesh.num_faces();
  std::vector<Vec3> fn(nf);
  for (int f = 0; f < nf; ++f) {
    const Tri& t = mesh.faces[f];
    fn[f] = normalized(face_normal(mesh.points, t));
  }
  // Signed dihedral angle per half-edge (0 on the boundary): positive where the surface is convex.
  std::vector<double> beta(3 * static_cast<size_t>(nf), 0.0);
  for (int h = 0; h < 3 * nf; ++h) {
    const int o = topo.opp(h);
    if (o < 0) continue;
    const Vec3 n1 = fn[Topology::face_of(h)], n2 = fn[Topology::face_of(o)];
    const Vec3 e = normalized(mesh.points[topo.to(h)] - mesh.points[topo.from(h)]);
    // MEPP and MEPP2 take asin of the clamped (n1 x n2) . e, not the full angle from atan2.
    beta[h] = std::asin(std::clamp(dot(cross(n1, n2), e), -1.0, 1.0));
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

// Heron's area of the triangle (a, b, c), from its side lengths as MEPP2 computes it.
double heron(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double x = norm(b - a), y = norm(c - b), z = norm(a - c);
  const double s = (x + y + z) / 2;
  return std::sqrt(std::max(0.0, s * (s - x) * (s - y) * (s - z)));
}

// One direction of MSDM2, as MEPP2's msdm2 filter computes it: windows on `test` (walked by wt), the
// curvatures of both meshes at radii and factor from the largest side of test's bounding box; ref's
// curvature matched to each test vertex through the closest face of ref, its three vertex curvatures
// weighted by the Heron areas of the triangles the (unprojected) test vertex forms with the opposite edges.
// Windowed samples weigh by their distance to the centre; each sample's matched twin lies at the closest
// point of a reached vertex, or the same fraction along the segment between the closest points of a clipped
// edge's ends, and weighs by its distance to the centre's closest point; the matched mean and deviation use
// those weights, the covariance sum(w_matched dx dy) / sum(w_windowed). Local values are averaged over the
// scales, then pooled over test's vertices.
double msdm2_one_way(Walker& wr, Walker& wt, const Msdm2Options& o, std::vector<double>& local) {
  const Mesh& ref = wr.mesh;
  const Mesh& test = wt.mesh;
  const double side = largest_side(test);
  const std::vector<double> radii = msdm2_radii(side, o);
  const TriangleBvh bvh(ref);
  const size_t nv = test.points.size();
  std::vector<int> face(nv);
  std::vector<Vec3> closest(nv);
  std::vector<std::array<double, 3>> heron_w(nv);
  int hint = 0;
  for (size_t v = 0; v < nv; ++v) {
    const ClosestHit hit = bvh.closest_from(test.points[v], hint);
    hint = hit.face;
    face[v] = hit.face;
    closest[v] = hit.point;
    const Tri& t = ref.faces[hit.face];
    const Vec3& q = test.points[v];
    std::array<double, 3> w{heron(q, ref.points[t[1]], ref.points[t[2]]), heron(q, ref.points[t[2]], ref.points[t[0]]),
                            heron(q, ref.points[t[0]], ref.points[t[1]])};
    const double sum = w[0] + w[1] + w[2];
    if (sum > 0) w = {w[0] / sum, w[1] / sum, w[2] / sum};
    else w = {1.0 / 3, 1.0 / 3, 1.0 / 3};
    heron_w[v] = w;
  }
  local.assign(nv, 0.0);
  std::vector<double> matched(nv);
  MsdmOptions combine = o.msdm;
  combine.combination_exponent = o.combination_exponent;
  struct Sample {
    double x, y, wx, wy;
  };
  std::vector<Sample> samples;
  for (int s = 0; s < o.scales; ++s) {
    const double rc = radii[s];
    const std::vector<double> kr = curvature_with(wr, rc, side), kt = curvature_with(wt, rc, side);
    for (size_t v = 0; v < nv; ++v) {
      const Tri& t = ref.faces[face[v]];
      matched[v] = heron_w[v][0] * kr[t[0]] + heron_w[v][1] * kr[t[1]] + heron_w[v][2] * kr[t[2]];
    }
    const double h = o.window_factor * rc, sigma = o.sigma_factor * h, inv = 1 / (2 * sigma * sigma);
    const auto& p = test.points;
    for (int v = 0; v < test.num_vertices(); ++v) {
      samples.clear();
      wt.walk(v, h, [&](int he, const Vec3& d, bool clipped, double t) {
        if (!clipped) return;
        const int u = wt.topo.from(he), w = wt.topo.to(he);
        const Vec3 m = closest[u] + (closest[w] - closest[u]) * t;
        samples.push_back({kt[u] * (1 - t) + kt[w] * t, matched[u] * (1 - t) + matched[w] * t,
                           std::exp(-norm2(p[u] + d - p[v]) * inv), std::exp(-norm2(m - closest[v]) * inv)});
      });
      for (int u : wt.reached())
        samples.push_back({kt[u], matched[u], std::exp(-norm2(p[u] - p[v]) * inv),
                           std::exp(-norm2(closest[u] - closest[v]) * inv)});
      double swx = 0, swy = 0, mx = 0, my = 0;
      bool same = true;
      for (const Sample& q : samples) {
        same = same && q.x == q.y;
        swx += q.wx, swy += q.wy;
        mx += q.wx * q.x, my += q.wy * q.y;
      }
      if (same) continue;  // identical curvatures: exactly 0
      mx /= swx, my /= swy;
      double vx = 0, vy = 0, cxy = 0;
      for (const Sample& q : samples) {
        vx += q.wx * (q.x - mx) * (q.x - mx);
        vy += q.wy * (q.y - my) * (q.y - my);
        cxy += q.wy * (q.x - mx) * (q.y - my);
      }
      const double sx = std::sqrt(vx / swx), sy = std::sqrt(vy / swy), sxy = cxy / swx;
      const double k = combine.stabiliser;
      const double L = std::max(mx, my) + k > 0 ? std::abs(mx - my) / (std::max(mx, my) + k) : 0;
      const double C = std::max(sx, sy) + k > 0 ? std::abs(sx - sy) / (std::max(sx, sy) + k) : 0;
      const double S = sx * sy + k > 0 ? std::abs(sx * sy - sxy) / (sx * sy + k) : 0;
      const double e = combine.combination_exponent;
      local[v] += std::pow(combine.weight_l * std::pow(L, e) + combine.weight_c * std::pow(C, e) +
                           combine.weight_s * std::pow(S, e), 1 / e) / o.scales;
    }
  }
  return minkowski(local, o.msdm.exponent);
}

}  // namespace

namespace {

// MEPP's local MSDM at v from the two windows (A's samples and B's, each on its own mesh with its own
// curvature): Gaussian-weighted mean and deviation per mesh over its own samples (distances to its own
// centre); the covariance pairs each sample i of one mesh with the nearest sample of the other among
// indices i - 2n .. i + 2n, n the difference of the counts, weighs by the distance to the degraded mesh's
// centre, and is the mean of the two halves (A into B, B into A).
double mepp_local(const std::vector<WindowSample>& sa, const std::vector<WindowSample>& sb, const Vec3& ca,
                  const Vec3& cb, double sigma, const MsdmOptions& o, const Progress& progress) {
  if (sa.empty() || sb.empty()) return 0;
  const double inv = 1 / (2 * sigma * sigma);
  auto stats = [&](const std::vector<WindowSample>& s, const Vec3& c, double& mean, double& dev) {
    double sw = 0, m = 0;
    for (const WindowSample& x : s) {
      const double w = static_cast<float>(std::exp(-norm2(x.point - c) * inv));
      sw += w;
      m += w * x.value;
    }
    mean = m / sw;
    double v = 0;
    for (const WindowSample& x : s) {
      const double w = static_cast<float>(std::exp(-norm2(x.point - c) * inv));
      v += w * (x.value - mean) * (x.value - mean);
    }
    dev = std::sqrt(v / sw);
  };
  double ma, da, mb, db;
  stats(sa, ca, ma, da);
  stats(sb, cb, mb, db);
  bool same = sa.size() == sb.size();
  for (size_t i = 0; same && i < sa.size(); ++i) same = sa[i].value == sb[i].value;
  if (same) return 0.0;  // identical curvatures: exactly 0, not the rounding residue of S
  const long n = std::labs(static_cast<long>(sa.size()) - static_cast<long>(sb.size()));
  auto half = [&](const std::vector<WindowSample>& s, double ms, const std::vector<WindowSample>& t, double mt) {
    double sw = 0, c = 0;
    const long nt = static_cast<long>(t.size());
    for (long i = 0; i < static_cast<long>(s.size()); ++i) {
      if ((i & 255) == 0) progress.check();  // windows of very different sizes make this quadratic
      const long lo = std::max(0L, i - 2 * n), hi = std::min(nt - 1, i + 2 * n);
      long best = std::min(std::max(lo, 0L), nt - 1);
      double bd = std::numeric_limits<double>::infinity();
      for (long j = lo; j <= hi; ++j) {
        const double dd = norm2(t[j].point - s[i].point);
        if (dd < bd) bd = dd, best = j;
      }
      const double w = static_cast<float>(std::exp(-norm2(s[i].point - cb) * inv));
      sw += w;
      c += w * (s[i].value - ms) * (t[best].value - mt);
    }
    return sw > 0 ? c / sw : 0.0;
  };
  const double cov = (half(sa, ma, sb, mb) + half(sb, mb, sa, ma)) / 2;
  const double k = o.stabiliser;
  const double L = std::max(ma, mb) + k > 0 ? std::abs(ma - mb) / (std::max(ma, mb) + k) : 0;
  const double C = std::max(da, db) + k > 0 ? std::abs(da - db) / (std::max(da, db) + k) : 0;
  const double S = da * db + k > 0 ? std::abs(da * db - cov) / (da * db + k) : 0;
  const double e = o.combination_exponent;
  return std::pow(o.weight_l * std::pow(L, e) + o.weight_c * std::pow(C, e) + o.weight_s * std::pow(S, e), 1 / e);
}

}  // namespace

MsdmResult msdm(const Mesh& a_in, const Mesh& b_in, const MsdmOptions& o, const Progress& progress) {
  if (a_in.points.size() != b_in.points.size() || a_in.faces != b_in.faces)
    throw ParameterError("MSDM needs two meshes with the same connectivity");
  const Mesh a = as_read_by_mepp(a_in, o.float_coordinates), b = as_read_by_mepp(b_in, o.float_coordinates);
  const double side = largest_side(a);
  Walker wa(a, &progress), wb(b, &progress);
  // Curvatures times L, without unit, so that the stabiliser K means the same whatever the mesh's size (K = 1
  // on this scale is MEPP's); the same for MSDM2.
  const std::vector<double> ka = curvature_with(wa, o.curvature_radius * side, side);
  const std::vector<double> kb = curvature_with(wb, o.curvature_radius * side, side);
  // Both meshes share the connectivity, so the same circulation order serves both walks.
  const MeppRings rings(a, wa.topo);
  MsdmResult r;
  r.local.resize(a.points.size());
  std::vector<int> mark(a.points.size(), -1), stack;
  std::vector<WindowSample> sa, sb;
  const double h = o.window * side, sigma = o.sigma * side;
  for (int v = 0; v < a.num_vertices(); ++v) {
    progress.check();
    mepp_window(a, rings, ka, v, h, 2 * v, mark, stack, sa);
    mepp_window(b, rings, kb, v, h, 2 * v + 1, mark, stack, sb);
    r.local[v] = mepp_local(sa, sb, a.points[v], b.points[v], sigma, o, progress);
  }
  r.msdm = minkowski(r.local, o.exponent);
  return r;
}

Msdm2Result msdm2(const Mesh& original_in, const Mesh& degraded_in, const Msdm2Options& o, const Progress& progress) {
  if (original_in.faces.empty() || degraded_in.faces.empty()) throw ParameterError("MSDM2 needs two non-empty meshes");
  const Mesh a = as_read_by_mepp(original_in, o.float_coordinates);
  const Mesh b = as_read_by_mepp(degraded_in, o.float_coordinates);
  Walker wa(a, &progress), wb(b, &progress);
  Msdm2Result r;
  r.original_to_degraded = msdm2_one_way(wa, wb, o, r.local_degraded);
  r.degraded_to_original = msdm2_one_way(wb, wa, o, r.local_original);
  r.msdm2 = (r.original_to_degraded + r.degraded_to_original) / 2;
  return r;
}

}  // namespace hwm
