// The remesher's surface mover (remesh/remesher.cpp): moves the vertices of a remesh over the input surface
// by walking its faces, keeps each vertex on its feature line (crease, boundary) or corner, and takes back any
// move that would fold a triangle or leave an angle below the floor at any level of the output's hierarchy.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <utility>
#include <vector>

#include "core/mesh.h"
#include "core/topology.h"
#include "metrics/closest_point.h"

namespace hwm::remesh_detail {

// Where each remesh vertex lies on the input: a face and its barycentric weights.
struct OnInput {
  int face = -1;
  std::array<double, 3> w{1, 0, 0};
};

// The sine of a triangle's smallest angle (the one opposite its shortest edge): twice its area over the
// product of its two longer edges; 0 without area.
double min_angle_sine(const Vec3& a, const Vec3& b, const Vec3& c);

constexpr double kSliver = 1e-3;       // a triangle's height over its longest edge below this: a sliver
constexpr double kFeatureCos = 0.7071;  // neighbouring input normals further apart than 45 degrees: a feature

// Moves remesh vertices over the input surface: a vertex goes to the closest point of its target among the
// input faces within a few face rings of where it lies, a walk on the surface that cannot jump across a
// thin part the way a closest-point projection can. `input_topology` is the input's (its opposite
// half-edges give the faces across each edge).
class SurfaceMover {
 public:
  SurfaceMover(Mesh& m, std::vector<OnInput>& where, const Mesh& input, const Topology& input_topology,
               const TriangleBvh& index);
  // Where a vertex may go: anywhere on the surface, along the input's feature lines (a crease or, for a
  // vertex on the remesh's boundary, the input's boundary), or nowhere (a corner of the feature lines).
  enum class Kind : std::uint8_t { kFree, kCrease, kCorner };
  Kind kind(int v) const { return kind_[v]; }
  void set_kind(int v, Kind k) { kind_[v] = k; }
  const Topology::Rings& rings() const { return rings_; }
  const Vec3& input_normal(int v) const { return normal_[where_[v].face]; }
  // A triangle turned over: its normal opposes the input's under its corners, or the normal of the input
  // face nearest to its centroid (the report's test, which also catches a triangle spanning a thin crest).
  bool folded(int f) const { return !(agreement(m_.faces[f]) > 0); }
  bool folded(const Tri& t) const { return !(agreement(t) > 0); }
  // The smaller cosine between the triangle's normal and those two references; -1 for a sliver (height
  // under kSliver of the longest edge), whose normal says nothing.
  double agreement(const Tri& t) const;
  // The mean of v's neighbours, moved `step` of the way and kept in the input's tangent plane under v; for a
  // vertex on a feature line, the mean of its neighbours on feature lines (it then slides along its line).
  Vec3 relaxed(int v, double step) const;
  // Moves v to the closest point of `target` among the input faces within a few face rings of where it lies
  // (for a vertex on a feature line, among those faces' feature edges; a corner stays).
  // A move is taken back when it would turn more of v's triangles against the input's normals under their
  // corners, or, turning as many, leave the smallest angle around v below the floor (when it was above it;
  // below, when smaller than it was): no step of the remesher creates a folded or degenerate triangle, and
  // one that unfolds a triangle is taken even if the angles then need raising.
  void move(int v, const Vec3& target);
  // The smallest sine of a triangle's smallest angle around v, over those that face the input's normals
  // under their corners, and how many do not.
  struct StarQuality {
    double min_sine = 1;
    int turned = 0;
  };
  // Over v's triangles at every level it belongs to (the output's, then the coarser levels').
  StarQuality star_quality(int v) const;
  // The folded triangles around v at every level it belongs to, then how far the worst of them is turned.
  double folds_around(int v) const;
  // Calls fn(triangle) for v's triangles in the output and in every coarser level that holds v.
  template <class Fn>
  void around(int v, Fn&& fn) const {
    for (int k = outgoing_.offset[v]; k < outgoing_.offset[v + 1]; ++k) fn(m_.faces[Topology::face_of(outgoing_.halfedge[k])]);
    for (const Level& l : coarse_)
      if (v < l.vertices)
        for (int k = l.out.offset[v]; k < l.out.offset[v + 1]; ++k) fn(l.faces[Topology::face_of(l.out.halfedge[k])]);
  }
  // Every triangle of every level, the output's first.
  template <class Fn>
  void each_triangle(Fn&& fn) const {
    for (const Tri& t : m_.faces) fn(t);
    for (const Level& l : coarse_)
      for (const Tri& t : l.faces) fn(t);
  }
  // The coarser levels of the output's hierarchy, kept as good as the output: `base` refined 0 .. levels - 1
  // times (subdivide() numbers the coarser vertices first, so their points are the output's first ones).
  void set_coarse_levels(const Mesh& base, int levels);
  void set_angle_floor(double degrees) { sin_floor_ = std::sin(degrees * std::numbers::pi / 180); }
  // Strict: a triangle counts as turned by the full test of folded() (which also asks the input face nearest
  // to its centroid, a search per triangle), for the few moves of the angle and fold repairs.
  void set_strict(bool on) { strict_ = on; }
  // Frozen: the base's vertices (the first ones) stay where they are. They do during the relaxation, coverage
  // and untangling, whose cheap test of a fold would not see one at level 0, and move only in the angle and
  // fold repairs, which check every level with the full test: level 0 starts as the base the decimation kept
  // free of folds and needles.
  void set_base_frozen(bool on) { frozen_ = on ? base_vertices_ : 0; }

 private:
  void search(int v, const Vec3& target);
 public:
  // A vertex on a crease or a tip: the input normals under it and under a neighbour differ by more than
  // 45 degrees. Relaxation leaves it where the map put it, on the feature.
  bool on_feature(int v) const;
  // A vertex's position and place on the input, to try a move and take it back.
  std::pair<Vec3, OnInput> state(int v) const { return {m_.points[v], where_[v]}; }
  void restore(int v, const std::pair<Vec3, OnInput>& s) { m_.points[v] = s.first, where_[v] = s.second; }
  double mean_edge(int v) const;

 private:
  // Input feature edges: the boundary, and edges whose two faces' normals are more than kCreaseDeg apart.
  // A remesh vertex lying on one (the map puts the vertices of base edges that follow a crease onto it) is a
  // crease vertex; one on an input vertex where the feature lines end or meet (not exactly two feature
  // edges) is a corner; a remesh boundary vertex is always on the boundary line.
  void classify_features();
  static constexpr double kCreaseDeg = 40;
  double sin_floor_ = 0;
  bool strict_ = false;
  struct Level {
    std::vector<Tri> faces;
    Topology::Outgoing out;
    int vertices = 0;
  };
  std::vector<Level> coarse_;
  int base_vertices_ = 0, frozen_ = 0;  // vertices below frozen_ do not move

  Mesh& m_;
  std::vector<OnInput>& where_;
  const Mesh& input_;
  const TriangleBvh& index_;
  Topology::Rings rings_;
  Topology::Outgoing outgoing_;
  std::vector<std::array<int, 3>> across_;
  std::vector<std::array<bool, 3>> feature_edge_;
  std::vector<Kind> kind_;
  std::vector<Vec3> normal_;
  std::vector<int> seen_, frontier_, next_;
};

}  // namespace hwm::remesh_detail
