#include "metrics/closest_point.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace hwm {

Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

std::array<double, 3> barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 v0 = b - a, v1 = c - a, v2 = p - a;
  const double d00 = dot(v0, v0), d01 = dot(v0, v1), d11 = dot(v1, v1), d20 = dot(v2, v0), d21 = dot(v2, v1);
  const double den = d00 * d11 - d01 * d01;
  if (!(den > 0)) return {1.0 / 3, 1.0 / 3, 1.0 / 3};
  const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  return {1 - v - w, v, w};
}

namespace {

// The faces in Morton order of their centroids (10 bits per axis over the bounding box; a stable radix
// sort, so equal codes keep file order). Files often list faces far from their predecessors (the shared
// bunny's consecutive faces are 35 edge lengths apart on average); in this order neighbours are stored
// together, and Metro's samples visited in it are neighbours too, each answer a tight hint for the next.
std::vector<int> morton_face_order(const Mesh& m) {
  const int nf = m.num_faces();
  const BoundingBox box = bounding_box(m.points);
  const Vec3 ext = box.max - box.min;
  auto spread = [](std::uint32_t v) {  // 10 bits to every third of 30
    v = (v | v << 16) & 0x030000ffu;
    v = (v | v << 8) & 0x0300f00fu;
    v = (v | v << 4) & 0x030c30c3u;
    return (v | v << 2) & 0x09249249u;
  };
  std::vector<std::uint32_t> code(nf);
  for (int f = 0; f < nf; ++f) {
    const Tri& t = m.faces[f];
    const Vec3 c = (m.points[t[0]] + m.points[t[1]] + m.points[t[2]]) / 3.0;
    std::uint32_t q[3];
    for (int k = 0; k < 3; ++k) {
      const double u = ext[k] > 0 ? (c[k] - box.min[k]) / ext[k] * 1024.0 : 0.0;
      q[k] = static_cast<std::uint32_t>(std::clamp(u, 0.0, 1023.0));
    }
    code[f] = spread(q[0]) | spread(q[1]) << 1 | spread(q[2]) << 2;
  }
  std::vector<int> order(nf), next(nf);
  for (int f = 0; f < nf; ++f) order[f] = f;
  constexpr int kBits = 15;
  for (int shift = 0; shift < 30; shift += kBits) {
    std::vector<int> count((1 << kBits) + 1, 0);
    for (int f : order) ++count[((code[f] >> shift) & ((1u << kBits) - 1)) + 1];
    for (int i = 1; i <= (1 << kBits); ++i) count[i] += count[i - 1];
    for (int f : order) next[count[(code[f] >> shift) & ((1u << kBits) - 1)]++] = f;
    order.swap(next);
  }
  return order;
}

}  // namespace

TriangleBvh::TriangleBvh(const Mesh& mesh, SpatialIndex index) {
  const int n = mesh.num_faces();
  std::vector<int> face(n);
  if (index == SpatialIndex::kGrid) {
    face = morton_face_order(mesh);
  } else {
    for (int f = 0; f < n; ++f) face[f] = f;
  }
  std::vector<Vec3> tri(3 * static_cast<size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) tri[3 * i + k] = mesh.points[mesh.faces[face[i]][k]];
  if (index == SpatialIndex::kHierarchy) {
    build_hierarchy(std::move(tri), std::move(face));
    return;
  }
  tri_ = std::move(tri);
  face_ = std::move(face);
  slot_.resize(n);
  for (int i = 0; i < n; ++i) slot_[face_[i]] = i;
  build_grid();
  if (!has_grid()) build_hierarchy(std::move(tri_), std::move(face_));  // no grid fits: the hierarchy alone
}

TriangleBvh::TriangleBvh(std::vector<Vec3> tri, std::vector<int> face) { build_hierarchy(std::move(tri), std::move(face)); }

TriangleBvh::~TriangleBvh() = default;

const TriangleBvh& TriangleBvh::tree() const {
  if (!nodes_.empty() || !has_grid()) return *this;
  std::call_once(hierarchy_once_, [&] { hierarchy_.reset(new TriangleBvh(tri_, face_)); });
  return *hierarchy_;
}

// `tri` lists three points per triangle, `face` the input face of each; both end up in leaf order.
void TriangleBvh::build_hierarchy(std::vector<Vec3> tri, std::vector<int> face) {
  const int n = static_cast<int>(face.size());
  std::vector<Vec3> centroid(n);
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) {
    centroid[i] = (tri[3 * i] + tri[3 * i + 1] + tri[3 * i + 2]) / 3.0;
    order[i] = i;
  }
  nodes_.clear();
  nodes_.reserve(2 * (n / 4 + 1));
  tri_.clear();
  face_.clear();
  slot_.clear();
  if (n == 0) return;
  nodes_.push_back({});
  build(0, 0, n, centroid, order);
  tri_.resize(3 * static_cast<size_t>(n));
  face_.resize(n);
  slot_.resize(n);
  for (int i = 0; i < n; ++i) {
    face_[i] = face[order[i]];
    slot_[face_[i]] = i;
    for (int k = 0; k < 3; ++k) tri_[3 * i + k] = tri[3 * static_cast<size_t>(order[i]) + k];
  }
  // Leaf boxes from the triangles themselves, inner boxes as unions (children come after their parent).
  for (int i = static_cast<int>(nodes_.size()) - 1; i >= 0; --i) {
    Node& nd = nodes_[i];
    for (int k = 0; k < 3; ++k) nd.lo[k] = INFINITY, nd.hi[k] = -INFINITY;
    auto grow = [&](const double* lo, const double* hi) {
      for (int k = 0; k < 3; ++k) nd.lo[k] = std::min(nd.lo[k], lo[k]), nd.hi[k] = std::max(nd.hi[k], hi[k]);
    };
    if (nd.count > 0) {
      for (int t = nd.first; t < nd.first + nd.count; ++t)
        for (int v = 0; v < 3; ++v) {
          const Vec3& p = tri_[3 * t + v];
          const double q[3] = {p.x, p.y, p.z};
          grow(q, q);
        }
    } else {
      grow(nodes_[i + 1].lo, nodes_[i + 1].hi);
      grow(nodes_[nd.first].lo, nodes_[nd.first].hi);
    }
  }
}

void TriangleBvh::build(int node, int begin, int end, std::vector<Vec3>& centroid, std::vector<int>& order) {
  if (end - begin <= 4) {
    nodes_[node].first = begin;
    nodes_[node].count = end - begin;
    return;
  }
  Vec3 lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
  for (int i = begin; i < end; ++i)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], centroid[order[i]][k]), hi[k] = std::max(hi[k], centroid[order[i]][k]);
  const Vec3 ext = hi - lo;
  const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
  const int mid = begin + (end - begin) / 2;
  // Ties broken by list index, so the tree does not depend on the standard library's nth_element.
  std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end, [&](int a, int b) {
    const double ca = centroid[a][axis], cb = centroid[b][axis];
    return ca < cb || (ca == cb && a < b);
  });
  nodes_[node].count = 0;
  const int left = static_cast<int>(nodes_.size());
  nodes_.push_back({});
  build(left, begin, mid, centroid, order);
  const int right = static_cast<int>(nodes_.size());
  nodes_.push_back({});
  nodes_[node].first = right;
  build(right, mid, end, centroid, order);
}

namespace {

constexpr auto kNoSkip = [](int) { return false; };
typedef float F4 __attribute__((vector_size(16)));  // GCC and Clang vector extension: SSE2 or NEON
constexpr double kGridCellScale = 0.7;        // cell side over the mean edge length
constexpr long long kGridCellsPerQuery = 27; // beyond this many cells the hierarchy is faster
constexpr double kGridMaxBoxCellsPerTriangle = 64;  // more, on average, and the grid costs more than it saves
constexpr unsigned kGridMaxCellTriangles = 64;      // a cell this crowded costs more than the hierarchy

inline double box_distance2(const double* lo, const double* hi, const Vec3& p) {
  double d = 0;
  for (int k = 0; k < 3; ++k) {
    const double v = p[k];
    const double e = v < lo[k] ? lo[k] - v : (v > hi[k] ? v - hi[k] : 0.0);
    d += e * e;
  }
  return d;
}

}  // namespace

ClosestHit TriangleBvh::closest(const Vec3& p, double bound2) const {
  if (nodes_.empty() && has_grid()) return tree().closest(p, bound2);
  ClosestHit best;
  best.distance2 = bound2;
  if (nodes_.empty()) return best;
  best = search(p, best, false, kNoSkip);
  if (best.face < 0 && std::isfinite(bound2)) return closest(p, INFINITY);  // the bound was too small
  return best;
}

ClosestHit TriangleBvh::closest_from(const Vec3& p, int hint_face) const {
  const bool hinted = hint_face >= 0 && hint_face < num_triangles();
  if (!has_grid() && !hinted) return closest(p);
  ClosestHit best;
  best.distance2 = INFINITY;
  const int t = hinted ? slot_[hint_face] : -1;
  if (hinted) {
    best.point = closest_on_triangle(p, tri_[3 * t], tri_[3 * t + 1], tri_[3 * t + 2]);
    best.distance2 = norm2(best.point - p);
    best.face = hint_face;
    if (!has_grid() || !std::isfinite(best.distance2)) return tree().search(p, best, true, kNoSkip);
  }
  // The cell of p first (the nearest cell of the grid for a point off it): it usually holds the answer,
  // which narrows the cells left to read when the hint was far (the previous sample at the other end of an
  // edge) or missing.
  double g[3];
  long long own[3];
  for (int k = 0; k < 3; ++k) {
    g[k] = (p[k] - grid_origin_[k]) * inv_cell_;
    if (!std::isfinite(g[k])) return tree().closest(p);
    own[k] = static_cast<long long>(std::clamp(std::floor(g[k]), 0.0, static_cast<double>(dims_[k] - 1)));
  }
  scan_cell(own[0], own[1], own[2], p, t, best);
  // Every triangle within the current distance crosses a cell of the box [p - r, p + r] (widened by a
  // hair, so that rounding cannot drop a cell whose boundary the answer lies on).
  long long lo[3], hi[3];
  auto box_cells = [&] {
    const double r = std::sqrt(best.distance2) * inv_cell_ * (1 + 1e-12) + 1e-9;
    long long cells = 1;
    for (int k = 0; k < 3; ++k) {
      const double top = static_cast<double>(dims_[k] - 1);
      lo[k] = static_cast<long long>(std::clamp(std::floor(g[k] - r), 0.0, top));
      hi[k] = static_cast<long long>(std::clamp(std::floor(g[k] + r), 0.0, top));
      cells *= hi[k] - lo[k] + 1;
    }
    return cells;
  };
  // No hint, or one too far for the box to be small: the neighbouring cells first (p's cell alone may
  // hold only the corner of a far triangle), which usually bring the distance down to p's own.
  if (!hinted || box_cells() > kGridCellsPerQuery) {
    for (long long z = std::max(own[2] - 1, 0LL); z <= std::min(own[2] + 1, dims_[2] - 1); ++z)
      for (long long y = std::max(own[1] - 1, 0LL); y <= std::min(own[1] + 1, dims_[1] - 1); ++y)
        for (long long x = std::max(own[0] - 1, 0LL); x <= std::min(own[0] + 1, dims_[0] - 1); ++x)
          if (x != own[0] || y != own[1] || z != own[2]) scan_cell(x, y, z, p, t, best);
    if (!(best.distance2 < INFINITY)) return tree().closest(p);
  }
  if (box_cells() > kGridCellsPerQuery) return tree().search(p, best, true, kNoSkip);
  for (long long z = lo[2]; z <= hi[2]; ++z)
    for (long long y = lo[1]; y <= hi[1]; ++y)
      for (long long x = lo[0]; x <= hi[0]; ++x)
        if (x != own[0] || y != own[1] || z != own[2]) scan_cell(x, y, z, p, t, best);
  return best;
}

// Fine cell (x, y, z) lives in block (x, y, z) / kBlock of the coarse grid, at local index
// x % kBlock + kBlock (y % kBlock) + kBlock^2 (z % kBlock); only blocks the surface reaches are stored.
constexpr int kBlockBits = 3, kBlock = 1 << kBlockBits, kBlockCells = kBlock * kBlock * kBlock;

inline long long TriangleBvh::fine_cell(long long x, long long y, long long z) const {
  const long long bx = x >> kBlockBits, by = y >> kBlockBits, bz = z >> kBlockBits;
  const int block = block_of_[bx + block_dims_[0] * (by + block_dims_[1] * bz)];
  if (block < 0) return -1;
  return static_cast<long long>(block) * kBlockCells + ((x & (kBlock - 1)) | (y & (kBlock - 1)) << kBlockBits | (z & (kBlock - 1)) << (2 * kBlockBits));
}

void TriangleBvh::scan_cell(long long x, long long y, long long z, const Vec3& p, int skip, ClosestHit& best) const {
  const long long c = fine_cell(x, y, z);
  if (c < 0) return;
  bool found = true;
  const Vec3 q = p - grid_origin_;
  const double slack = 1e-6 * (frame_scale_ + std::fabs(q.x) + std::fabs(q.y) + std::fabs(q.z));
  const F4 qx = F4{1, 1, 1, 1} * static_cast<float>(q.x), qy = F4{1, 1, 1, 1} * static_cast<float>(q.y),
           qz = F4{1, 1, 1, 1} * static_cast<float>(q.z);
  for (unsigned i = cell_start_[c], end = cell_start_[c + 1]; i < end; ++i) {
    const int t = cell_tri_[i];
    if (t == skip) continue;
    // A lower bound from the triangle's plane and edge lines: the height above the plane, and how far the
    // projection falls outside the nearest edge line (coordinates from the grid origin), four dot products
    // in one float vector. The frames and this arithmetic are floats; `slack` covers their rounding, so a
    // triangle is never dropped that the exact computation would rank first.
    F4 cx, cy, cz, cd;
    const float* f = &frame_[16 * static_cast<size_t>(t)];
    std::memcpy(&cx, f, sizeof cx);
    std::memcpy(&cy, f + 4, sizeof cy);
    std::memcpy(&cz, f + 8, sizeof cz);
    std::memcpy(&cd, f + 12, sizeof cd);
    const F4 r = cx * qx + cy * qy + cz * qz - cd;
    const double h = std::fabs(r[0]) - slack;
    const double w = std::max({r[1], r[2], r[3]}) - slack;
    const double bh = h > 0 ? h : 0.0, bw = w > 0 ? w : 0.0;
    if (bh * bh + bw * bw > best.distance2) continue;
    take(t, p, closest_on_triangle(p, tri_[3 * t], tri_[3 * t + 1], tri_[3 * t + 2]), best, found);
  }
}

// The fine cells of a triangle's box, for a, b, c its corners from the grid origin.
void TriangleBvh::cell_box(const Vec3& a, const Vec3& b, const Vec3& c, long long* lo, long long* hi) const {
  for (int k = 0; k < 3; ++k) {
    lo[k] = std::clamp(static_cast<long long>(std::floor(std::min({a[k], b[k], c[k]}) * inv_cell_)), 0LL, dims_[k] - 1);
    hi[k] = std::clamp(static_cast<long long>(std::floor(std::max({a[k], b[k], c[k]}) * inv_cell_)), 0LL, dims_[k] - 1);
  }
}

// A grid only pays where triangles are of similar sizes: a few huge ones (a vertex thrown 1e9 away) would
// cover millions of cells each, and push the rest of the surface into a handful of crowded cells, and every
// query would then read thousands of triangles. Such a mesh gets the hierarchy alone (the same answers).
void TriangleBvh::drop_grid() {
  block_of_.clear(), block_of_.shrink_to_fit();
  frame_.clear(), frame_.shrink_to_fit();
  inv_cell_ = 0;
}

// The grid's cell from the mean edge length, bounded so that the coarse grid stays within a few cells per
// triangle whatever the shape; the origin, the dimensions; 0 when the mesh's extent is not finite.
double TriangleBvh::size_grid() {
  const int n = num_triangles();
  double edges = 0;
  for (int t = 0; t < n; ++t)
    edges += norm(tri_[3 * t + 1] - tri_[3 * t]) + norm(tri_[3 * t + 2] - tri_[3 * t + 1]) + norm(tri_[3 * t] - tri_[3 * t + 2]);
  const BoundingBox box = bounding_box(tri_);
  double ext[3];
  for (int k = 0; k < 3; ++k) ext[k] = box.max[k] - box.min[k];
  const double largest = std::max({ext[0], ext[1], ext[2]});
  double cell = kGridCellScale * edges / (3.0 * n);
  if (!std::isfinite(largest) || !std::isfinite(cell)) return 0;
  cell = std::max({cell, largest / 65536, 1e-300});
  auto coarse_cells = [&](double s) {
    double c = 1;
    for (int k = 0; k < 3; ++k) c *= std::floor(ext[k] / (s * kBlock)) + 1;
    return c;
  };
  while (coarse_cells(cell) > 4.0 * n + 64) cell *= 1.25;
  inv_cell_ = 1 / cell;
  grid_origin_ = box.min;
  for (int k = 0; k < 3; ++k) {
    dims_[k] = static_cast<long long>(std::floor(ext[k] * inv_cell_)) + 1;
    block_dims_[k] = (dims_[k] + kBlock - 1) >> kBlockBits;
  }
  frame_.assign(16 * static_cast<size_t>(n), 0.0f);
  frame_scale_ = ext[0] + ext[1] + ext[2];
  block_of_.assign(static_cast<size_t>(block_dims_[0] * block_dims_[1] * block_dims_[2]), -1);
  return cell;
}

// The first pass (in Morton order, so spatially coherent): the blocks the triangles' boxes reach numbered in the
// order they are first reached. Gives up (-1) as soon as the boxes have covered more cells than the bound
// allows, before the box that passes it is walked.
int TriangleBvh::number_blocks() {
  const int n = num_triangles();
  const double max_box_cells = kGridMaxBoxCellsPerTriangle * n + 4096;
  double box_cells = 0;
  int blocks = 0;
  for (int t = 0; t < n; ++t) {
    long long lo[3], hi[3];
    cell_box(tri_[3 * t] - grid_origin_, tri_[3 * t + 1] - grid_origin_, tri_[3 * t + 2] - grid_origin_, lo, hi);
    box_cells += static_cast<double>(hi[0] - lo[0] + 1) * static_cast<double>(hi[1] - lo[1] + 1) * static_cast<double>(hi[2] - lo[2] + 1);
    if (box_cells > max_box_cells) return -1;
    for (long long z = lo[2] >> kBlockBits; z <= hi[2] >> kBlockBits; ++z)
      for (long long y = lo[1] >> kBlockBits; y <= hi[1] >> kBlockBits; ++y)
        for (long long x = lo[0] >> kBlockBits; x <= hi[0] >> kBlockBits; ++x) {
          int& block = block_of_[x + block_dims_[0] * (y + block_dims_[1] * z)];
          if (block < 0) block = blocks++;
        }
  }
  return blocks;
}

// Triangle t's frame, column by column (x, y, z, offset) over the rows: the plane, then the three edge lines
// negated, so that row . (q, -1) is the height for the first and the outside distance for the others. A
// degenerate triangle keeps the zero frame: bound 0, computed exactly.
void TriangleBvh::set_frame(int t, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& nrm, double area2) {
  float* f = &frame_[16 * static_cast<size_t>(t)];
  const Vec3 un = nrm / area2;
  f[0] = static_cast<float>(un.x), f[4] = static_cast<float>(un.y), f[8] = static_cast<float>(un.z);
  f[12] = static_cast<float>(dot(un, a));
  const Vec3* v[3] = {&a, &b, &c};
  for (int i = 0; i < 3; ++i) {
    const Vec3 e = *v[(i + 1) % 3] - *v[i];
    const double len = norm(e);
    if (!(len > 0)) continue;
    const Vec3 m = cross(un, e) / len;  // in the plane, pointing into the triangle
    f[1 + i] = static_cast<float>(-m.x), f[5 + i] = static_cast<float>(-m.y), f[9 + i] = static_cast<float>(-m.z);
    f[13 + i] = static_cast<float>(-dot(m, *v[i]));
  }
}

// Three passes over the triangles (in Morton order, so spatially coherent): the first numbers the blocks their
// boxes reach in the order they are first reached, the second counts each fine cell's triangles (and sets the
// frames), the third files them, in slot order within a cell, only in the cells the triangle's plane crosses
// (with a wide margin against rounding). The second gives up when a cell would hold too many triangles.
void TriangleBvh::build_grid() {
  const int n = num_triangles();
  if (n == 0 || has_grid()) return;
  const double cell = size_grid();
  if (!(cell > 0)) return;
  const int blocks = number_blocks();
  if (blocks < 0) return drop_grid();
  std::vector<unsigned> start(static_cast<size_t>(blocks) * kBlockCells + 1, 0);
  std::vector<int> tris;
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      if (*std::max_element(start.begin(), start.end()) > kGridMaxCellTriangles) return drop_grid();
      for (size_t i = 1; i < start.size(); ++i) start[i] += start[i - 1];
      tris.resize(start.back());
    }
    std::vector<unsigned> fill;
    if (pass == 1) fill.assign(start.begin(), start.end() - 1);
    for (int t = 0; t < n; ++t) {
      const Vec3 a = tri_[3 * t] - grid_origin_, b = tri_[3 * t + 1] - grid_origin_, c = tri_[3 * t + 2] - grid_origin_;
      long long lo[3], hi[3];
      cell_box(a, b, c, lo, hi);
      const Vec3 nrm = cross(b - a, c - a);
      const double area2 = norm(nrm);
      if (pass == 0 && area2 > 0) set_frame(t, a, b, c, nrm, area2);
      const double reach = 0.5 * cell * (std::fabs(nrm.x) + std::fabs(nrm.y) + std::fabs(nrm.z)) * (1 + 1e-6);
      for (long long z = lo[2]; z <= hi[2]; ++z)
        for (long long y = lo[1]; y <= hi[1]; ++y)
          for (long long x = lo[0]; x <= hi[0]; ++x) {
            const Vec3 centre{(x + 0.5) * cell, (y + 0.5) * cell, (z + 0.5) * cell};
            if (!(std::fabs(dot(nrm, centre - a)) <= reach)) continue;
            if (pass == 0) ++start[fine_cell(x, y, z) + 1];
            else tris[fill[fine_cell(x, y, z)]++] = t;
          }
    }
  }
  cell_start_ = std::move(start);
  cell_tri_ = std::move(tris);
}

ClosestHit TriangleBvh::closest_facing(const Vec3& p, const Vec3& normal) const {
  if (nodes_.empty() && has_grid()) return tree().closest_facing(p, normal);
  ClosestHit best;
  best.distance2 = INFINITY;
  if (nodes_.empty()) return best;
  return search(p, best, false, [&](int t) {
    const Vec3 &a = tri_[3 * t], &b = tri_[3 * t + 1], &c = tri_[3 * t + 2];
    return dot(cross(b - a, c - a), normal) <= 0;
  });
}

template <class Skip>
inline void TriangleBvh::consider(int t, const Vec3& p, ClosestHit& best, bool& found, const Skip& skip) const {
  const Vec3 &a = tri_[3 * t], &b = tri_[3 * t + 1], &c = tri_[3 * t + 2];
  // The triangle's own box first: most triangles of a visited leaf are farther than the best so far.
  double lo[3], hi[3];
  for (int k = 0; k < 3; ++k) lo[k] = std::min({a[k], b[k], c[k]}), hi[k] = std::max({a[k], b[k], c[k]});
  if (box_distance2(lo, hi, p) > best.distance2 || skip(t)) return;
  take(t, p, closest_on_triangle(p, a, b, c), best, found);
}

inline void TriangleBvh::take(int t, const Vec3& p, const Vec3& q, ClosestHit& best, bool& found) const {
  const double d2 = norm2(q - p);
  // Equal distances keep the lower input face, so the reported face is order independent.
  if (d2 < best.distance2 || (d2 == best.distance2 && (!found || face_[t] < best.face))) {
    best.distance2 = d2;
    best.point = q;
    best.face = face_[t];
    found = true;
  }
}

template <class Skip>
ClosestHit TriangleBvh::search(const Vec3& p, ClosestHit best, bool found, const Skip& skip) const {
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const int ni = stack[--top];
    const Node& nd = nodes_[ni];
    if (box_distance2(nd.lo, nd.hi, p) > best.distance2) continue;
    if (nd.count > 0) {
      for (int t = nd.first; t < nd.first + nd.count; ++t) consider(t, p, best, found, skip);
      continue;
    }
    const int l = ni + 1, r = nd.first;
    const double dl = box_distance2(nodes_[l].lo, nodes_[l].hi, p);
    const double dr = box_distance2(nodes_[r].lo, nodes_[r].hi, p);
    if (dl <= dr) {
      if (dr <= best.distance2) stack[top++] = r;
      if (dl <= best.distance2) stack[top++] = l;
    } else {
      if (dl <= best.distance2) stack[top++] = l;
      if (dr <= best.distance2) stack[top++] = r;
    }
  }
  return best;
}

}  // namespace hwm
