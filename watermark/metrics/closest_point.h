// Closest points on a triangle mesh through a bounding-volume hierarchy (median split, 4 triangles per
// leaf, nearer child first, pruning by the best distance so far), or a uniform grid for runs of nearby
// queries (SpatialIndex::kGrid). A query may pass an upper bound (for example the previous sample's
// distance plus the step between the samples), which only prunes: the answer is the exact minimum whatever
// the bound, so results do not depend on the visiting order or on how samples are split across threads.
// Used by the Metro-style distances, MSDM2 and the remesher.
#pragma once

#include <array>
#include <memory>
#include <mutex>
#include <vector>

#include "core/mesh.h"

namespace hwm {

struct ClosestHit {
  double distance2 = 0;
  Vec3 point;
  int face = -1;
};

// Closest point to p on triangle (a, b, c) (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);
// Barycentric coordinates of p (on or near triangle a, b, c); a degenerate triangle gives its centroid's.
std::array<double, 3> barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// Which structure a TriangleBvh searches. kGrid suits long runs of nearby queries (Metro's samples): the
// uniform grid answers them, and the hierarchy is built only when a query needs it (a far hint, a point
// off the grid, closest() and closest_facing()).
enum class SpatialIndex { kHierarchy, kGrid };

class TriangleBvh {
 public:
  explicit TriangleBvh(const Mesh& mesh, SpatialIndex index = SpatialIndex::kHierarchy);
  ~TriangleBvh();
  TriangleBvh(const TriangleBvh&) = delete;
  TriangleBvh& operator=(const TriangleBvh&) = delete;
  // The closest point of the mesh to p. `bound2`, when finite, must be at least the true squared distance.
  ClosestHit closest(const Vec3& p, double bound2 = INFINITY) const;
  // Starts from the exact distance to `hint_face` (for example the previous sample's answer), which prunes
  // far more than a distance bound; the answer is the same as closest(p). A hint of -1 is allowed.
  ClosestHit closest_from(const Vec3& p, int hint_face) const;
  // The closest point among the triangles whose normal makes an acute angle with `normal` (the remesher's
  // projection, which must not snap to the far side of a thin part); face -1 when no triangle faces that way.
  ClosestHit closest_facing(const Vec3& p, const Vec3& normal) const;
  int num_triangles() const { return static_cast<int>(face_.size()); }
  // The input faces in the order the index stores them: leaf order of the hierarchy, or with kGrid the
  // Morton order of their centroids. Either is spatially coherent, a good order to visit the faces in.
  const std::vector<int>& faces_in_order() const { return face_; }
  // kGrid: cubic cells about 0.7 mean edge lengths wide, each listing the triangles whose plane crosses it,
  // stored in 8x8x8 blocks of which only those the surface reaches exist. closest_from reads only the
  // cells within the hint's distance of p and turns to the hierarchy when that distance spans more than 27
  // cells. The answers are the same, bit for bit, whichever structure gives them.
  bool has_grid() const { return !cell_start_.empty(); }
  bool hierarchy_built() const { return !nodes_.empty() || hierarchy_ != nullptr; }

 private:
  struct Node {
    double lo[3], hi[3];
    int first;  // leaf: first triangle; inner: right child (left child is this + 1)
    int count;  // leaf: triangles (> 0); inner: 0
  };
  TriangleBvh(std::vector<Vec3> tri, std::vector<int> face);  // a hierarchy over these triangles
  void build_hierarchy(std::vector<Vec3> tri, std::vector<int> face);
  void build(int node, int begin, int end, std::vector<Vec3>& centroid, std::vector<int>& order);
  void build_grid();
  // build_grid's steps (closest_point.cpp).
  double size_grid();
  int number_blocks();
  void set_frame(int t, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& nrm, double area2);
  void cell_box(const Vec3& a, const Vec3& b, const Vec3& c, long long* lo, long long* hi) const;
  void drop_grid();
  const TriangleBvh& tree() const;  // the hierarchy: this one, or with kGrid one built on first use
  std::vector<Node> nodes_;
  // Triangles by slot: leaf order of the hierarchy, or Morton order with kGrid.
  std::vector<Vec3> tri_;  // three points per slot
  std::vector<int> face_;  // the input face of each slot
  std::vector<int> slot_;  // the slot of each input face
  template <class Skip>  // Skip(slot) true: the triangle is left out
  ClosestHit search(const Vec3& p, ClosestHit best, bool found, const Skip& skip) const;
  template <class Skip>
  void consider(int t, const Vec3& p, ClosestHit& best, bool& found, const Skip& skip) const;
  void take(int t, const Vec3& p, const Vec3& q, ClosestHit& best, bool& found) const;
  void scan_cell(long long x, long long y, long long z, const Vec3& p, int skip, ClosestHit& best) const;
  long long fine_cell(long long x, long long y, long long z) const;  // -1: in a block the surface misses
  std::vector<int> block_of_;          // coarse grid of 8^3-cell blocks: the stored block, or -1
  long long block_dims_[3] = {0, 0, 0};
  std::vector<unsigned> cell_start_;   // per fine cell of the stored blocks: its range in cell_tri_
  std::vector<int> cell_tri_;  // triangle slots
  // Per slot, from the grid origin, as four float columns (x, y, z, offset) of four rows: the unit normal
  // and its offset, then the three inward edge normals in the plane with their offsets, negated (one
  // cache line per triangle).
  std::vector<float> frame_;
  double frame_scale_ = 0;
  Vec3 grid_origin_;
  double inv_cell_ = 0;
  long long dims_[3] = {0, 0, 0};
  mutable std::once_flag hierarchy_once_;
  mutable std::unique_ptr<TriangleBvh> hierarchy_;
};

}  // namespace hwm
