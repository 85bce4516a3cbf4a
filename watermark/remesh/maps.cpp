#include "remesh/maps.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include "attacks/decimation.h"
#include "core/error.h"
#include "core/openmesh_bridge.h"
#include "metrics/closest_point.h"

namespace hwm {

namespace {

using Collapse = BaseParametrization::Collapse;

// Records each collapse, with the flattened one-ring of the removed vertex, before OpenMesh performs it. A
// binary module: it also refuses the collapses whose flattened ring would fold (below).
template <class MeshT>
class ModRecordT : public OpenMesh::Decimater::ModBaseT<MeshT> {
 public:
  DECIMATING_MODULE(ModRecordT, MeshT, Record);
  explicit ModRecordT(MeshT& mesh) : Base(mesh, true) {}
  // Legal when the kept vertex's fan over the flattened ring is a valid triangulation (every new triangle
  // counter-clockwise, like the removed vertex's wedges): then the collapse maps the ring onto itself
  // one to one and the parametrisation cannot fold.
  float collapse_priority(const CollapseInfo& ci) override {
    const Collapse c = record(Base::mesh(), ci);
    const int k = static_cast<int>(c.ring.size());
    int at = -1;
    for (int i = 0; i < k; ++i)
      if (c.ring[i] == c.kept) at = i;
    if (at < 0) return Base::ILLEGAL_COLLAPSE;
    const auto& o = c.flat[at];
    for (int i = 0; i < (c.open ? k - 1 : k); ++i) {
      const int j = (i + 1) % k;
      const auto &a = c.flat[i], &b = c.flat[j];
      if (!(a[0] * b[1] - b[0] * a[1] > 0)) return Base::ILLEGAL_COLLAPSE;  // a wedge of more than half a turn
      if (i == at || j == at) continue;
      if (!((a[0] - o[0]) * (b[1] - o[1]) - (b[0] - o[0]) * (a[1] - o[1]) > 0)) return Base::ILLEGAL_COLLAPSE;
    }
    // Nor may a new triangle turn against the input's normal at any of its corners (all input vertices):
    // one that does spans a thin part (corners on both sides of a limb, a fin, across a spike), which the
    // map cannot unfold afterwards. So the base keeps vertices on thin parts and at tips.
    if (normals) {
      const auto pk = Base::mesh().point(ci.v1);
      for (int i = 0; i < (c.open ? k - 1 : k); ++i) {
        const int a = c.ring[i], b = c.ring[(i + 1) % k];
        if (a == c.kept || b == c.kept) continue;
        const auto pa = Base::mesh().point(OpenMesh::VertexHandle(a)), pb = Base::mesh().point(OpenMesh::VertexHandle(b));
        const auto n = OpenMesh::cross(pa - pk, pb - pk);
        const Vec3 nn{n[0], n[1], n[2]};
        for (int corner : {c.kept, a, b})
          if (!(dot(nn, (*normals)[corner]) > 0)) return Base::ILLEGAL_COLLAPSE;
        if (index) {  // and the input face nearest to its centroid (the report's test of a flipped triangle)
          const Vec3 g{(pk[0] + pa[0] + pb[0]) / 3, (pk[1] + pa[1] + pb[1]) / 3, (pk[2] + pa[2] + pb[2]) / 3};
          const ClosestHit h = index->closest(g);
          if (!(dot(nn, (*face_normals)[h.face]) > 0)) return Base::ILLEGAL_COLLAPSE;
        }
      }
    }
    return Base::LEGAL_COLLAPSE;
  }
  const std::vector<Vec3>* normals = nullptr;  // the input's vertex normals, by input vertex
  const TriangleBvh* index = nullptr;           // the input's faces
  const std::vector<Vec3>* face_normals = nullptr;
  void preprocess_collapse(const CollapseInfo& ci) override { out->push_back(record(Base::mesh(), ci)); }
  std::vector<Collapse>* out = nullptr;

 private:
  static Collapse record(const MeshT& m, const CollapseInfo& ci) {
    Collapse c;
    c.removed = ci.v0.idx();
    c.kept = ci.v1.idx();
    c.open = m.is_boundary(ci.v0);
    // The ring in face order: each outgoing half-edge h with a face gives the face (v0, to(h), to(next(h)));
    // the next face around is that of opposite(prev(h)). On the boundary, start where the hole ends.
    auto h0 = m.halfedge_handle(ci.v0);
    if (c.open) {
      for (auto h : m.voh_range(ci.v0))
        if (!m.is_boundary(h) && m.is_boundary(m.opposite_halfedge_handle(h))) h0 = h;
    }
    auto h = h0;
    do {
      c.ring.push_back(m.to_vertex_handle(h).idx());
      if (m.is_boundary(h)) break;  // open ring: the last vertex
      h = m.opposite_halfedge_handle(m.prev_halfedge_handle(h));
    } while (h != h0);
    // Conformal flattening (MAPS): angle theta_i at v0 between ring i and i + 1, scaled by a so that they
    // sum to a full turn (half a turn on the boundary); lengths, relative to their mean, raised to a.
    const int k = static_cast<int>(c.ring.size());
    const int wedges = c.open ? k - 1 : k;
    const auto p0 = m.point(ci.v0);
    std::vector<double> len(k), theta(wedges);
    double mean = 0, total = 0;
    for (int i = 0; i < k; ++i) mean += len[i] = (m.point(OpenMesh::VertexHandle(c.ring[i])) - p0).norm();
    mean /= std::max(1, k);
    for (int i = 0; i < wedges; ++i) {
      const auto a = m.point(OpenMesh::VertexHandle(c.ring[i])) - p0;
      const auto b = m.point(OpenMesh::VertexHandle(c.ring[(i + 1) % k])) - p0;
      theta[i] = std::atan2(OpenMesh::cross(a, b).norm(), OpenMesh::dot(a, b));
      total += theta[i];
    }
    const double turn = c.open ? std::numbers::pi : 2 * std::numbers::pi;
    const double power = total > 0 ? turn / total : 1.0;
    double phi = 0;
    c.flat.resize(k);
    for (int i = 0; i < k; ++i) {
      const double r = mean > 0 ? std::pow(len[i] / mean, power) : 0.0;
      c.flat[i] = {r * std::cos(phi), r * std::sin(phi)};
      if (i < wedges) phi += theta[i] * power;
    }
    return c;
  }
};

// Barycentric weights of q in the 2D triangle (a, b, c); a degenerate triangle gives -infinity weights.
std::array<double, 3> weights_2d(const std::array<double, 2>& q, const std::array<double, 2>& a,
                                 const std::array<double, 2>& b, const std::array<double, 2>& c) {
  const double det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
  if (!(std::fabs(det) > 0)) return {-INFINITY, -INFINITY, -INFINITY};
  const double u = ((b[0] - q[0]) * (c[1] - q[1]) - (c[0] - q[0]) * (b[1] - q[1])) / det;
  const double v = ((c[0] - q[0]) * (a[1] - q[1]) - (a[0] - q[0]) * (c[1] - q[1])) / det;
  return {u, v, 1 - u - v};
}

}  // namespace

std::uint64_t triangle_key(int a, int b, int c) {
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
  return static_cast<std::uint64_t>(a) << 42 | static_cast<std::uint64_t>(b) << 21 | static_cast<std::uint64_t>(c);
}

BaseParametrization::BaseParametrization(const Mesh& input, int target, Progress& progress)
    : input_points_(input.points) {
  if (input.num_vertices() >= (1 << 21)) throw ParameterError("the remesher takes meshes of fewer than 2^21 vertices");
  OMesh om = to_openmesh(input);
  progress.check();
  om.request_face_normals();
  om.update_face_normals();
  OMeshDecimater dec(om);
  add_guarded_quadric(dec);
  ModRecordT<OMesh>::Handle recorder;
  dec.add(recorder);
  dec.module(recorder).out = &collapses_;
  const std::vector<Vec3> normals = vertex_normals(input.points, input.faces);
  dec.module(recorder).normals = &normals;
  const TriangleBvh input_index(input, SpatialIndex::kGrid);
  std::vector<Vec3> face_normals(input.faces.size());
  for (int f = 0; f < input.num_faces(); ++f) {
    const Tri& t = input.faces[f];
    face_normals[f] = face_normal(input.points, t);
  }
  dec.module(recorder).index = &input_index;
  dec.module(recorder).face_normals = &face_normals;
  if (!dec.initialize()) throw Error("the OpenMesh decimater failed to initialise");
  dec.decimate_to(static_cast<size_t>(std::max(4, target)));
  progress.check();
  // The base in input vertex numbers, compacted in input order.
  std::vector<int> index(input.num_vertices(), -1);
  for (auto v : om.vertices())
    if (!om.status(v).deleted()) index[v.idx()] = 0;
  for (int v = 0; v < input.num_vertices(); ++v)
    if (index[v] == 0) {
      index[v] = static_cast<int>(source_.size());
      source_.push_back(v);
      base_.points.push_back(input.points[v]);
    }
  for (auto f : om.faces()) {
    if (om.status(f).deleted()) continue;
    Tri t{};
    int k = 0;
    for (auto v : om.fv_range(f)) t[k++] = index[v.idx()];
    base_.faces.push_back(t);
  }
}

std::vector<Vec3> BaseParametrization::to_input(const std::vector<SurfacePoint>& on_base,
                                                std::vector<SurfacePoint>* on_input) const {
  std::vector<SurfacePoint> pts = on_base;
  std::unordered_map<std::uint64_t, std::vector<int>> in_face;
  for (size_t i = 0; i < pts.size(); ++i) {
    for (int& v : pts[i].tri) v = source_.at(v);
    in_face[triangle_key(pts[i].tri[0], pts[i].tri[1], pts[i].tri[2])].push_back(static_cast<int>(i));
  }
  // Undo the collapses, last first: the points on each face the collapse made move to the faces it removed.
  for (auto c = collapses_.rbegin(); c != collapses_.rend(); ++c) {
    const int k = static_cast<int>(c->ring.size());
    const int wedges = c->open ? k - 1 : k;
    auto flat_of = [&](int v) -> std::array<double, 2> {
      if (v == c->removed) return {0, 0};
      for (int i = 0; i < k; ++i)
        if (c->ring[i] == v) return c->flat[i];
      return {0, 0};  // not reached: the face lies in the ring
    };
    for (int i = 0; i < wedges; ++i) {
      const int a = c->ring[i], b = c->ring[(i + 1) % k];
      if (a == c->kept || b == c->kept) continue;
      const auto it = in_face.find(triangle_key(c->kept, a, b));
      if (it == in_face.end()) continue;
      const std::vector<int> moving = std::move(it->second);
      in_face.erase(it);
      for (int pi : moving) {
        SurfacePoint& p = pts[pi];
        std::array<double, 2> q{0, 0};
        for (int j = 0; j < 3; ++j) {
          const auto f = flat_of(p.tri[j]);
          q[0] += p.w[j] * f[0], q[1] += p.w[j] * f[1];
        }
        // The wedge of the removed vertex that holds q (or, past the flattened ring's edge, the nearest).
        int best = 0;
        std::array<double, 3> best_w{-INFINITY, -INFINITY, -INFINITY};
        for (int w = 0; w < wedges; ++w) {
          const auto bw = weights_2d(q, {0, 0}, c->flat[w], c->flat[(w + 1) % k]);
          if (std::min({bw[0], bw[1], bw[2]}) > std::min({best_w[0], best_w[1], best_w[2]})) best = w, best_w = bw;
        }
        double sum = 0;
        for (double& x : best_w) sum += x = std::isfinite(x) ? std::max(0.0, x) : 0.0;
        if (!(sum > 0)) best_w = {1, 0, 0}, sum = 1;
        p.tri = {c->removed, c->ring[best], c->ring[(best + 1) % k]};
        for (double& x : best_w) x /= sum;
        p.w = best_w;
        in_face[triangle_key(p.tri[0], p.tri[1], p.tri[2])].push_back(pi);
      }
    }
  }
  std::vector<Vec3> out(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const SurfacePoint& p = pts[i];
    out[i] = input_points_[p.tri[0]] * p.w[0] + input_points_[p.tri[1]] * p.w[1] + input_points_[p.tri[2]] * p.w[2];
  }
  if (on_input) *on_input = std::move(pts);
  return out;
}

}  // namespace hwm
