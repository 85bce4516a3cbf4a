// A map from a decimated base mesh back onto its input, in the manner of MAPS (Lee, Sweldens, Schroeder,
// Cowsar and Dobkin, SIGGRAPH 1998) with half-edge collapses: before each collapse the removed vertex's
// one-ring is flattened conformally (angles at the vertex scaled to a full turn, or a half turn on the
// boundary, lengths raised to the same power), and the collapse is recorded with that flattening. Replayed
// backwards, the records carry any point given on a base face through every vertex split onto a face of the
// input, so the remesher's points land on the input surface wherever the base's parameter domain reaches,
// thin parts included. docs/remesh.md.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/mesh.h"
#include "core/progress.h"

namespace hwm {

// A point on a triangle of some mesh: its three vertices and barycentric weights.
struct SurfacePoint {
  std::array<int, 3> tri;
  std::array<double, 3> w;
};

// The same key for a triangle whatever the order of its vertices (indices below 2^21).
std::uint64_t triangle_key(int a, int b, int c);

class BaseParametrization {
 public:
  // Quadric decimation of `input` (a manifold triangle mesh) to about `target` vertices, with the remesher's
  // guards (no normal turned by more than 60 degrees, no triangle of aspect ratio above 10), topology kept.
  BaseParametrization(const Mesh& input, int target, Progress& progress = null_progress());
  // The base mesh: vertex i is input vertex base_source()[i], at its input position.
  const Mesh& base() const { return base_; }
  const std::vector<int>& base_source() const { return source_; }
  // Points given on base faces (base vertex indices) carried back onto the input: their positions on the
  // input surface, and, when `on_input` is given, the input triangle and weights of each.
  std::vector<Vec3> to_input(const std::vector<SurfacePoint>& on_base, std::vector<SurfacePoint>* on_input = nullptr) const;
  int collapses() const { return static_cast<int>(collapses_.size()); }

  // One recorded half-edge collapse: `removed` went into `kept`; `ring` is the removed vertex's one-ring in
  // face order (open on the boundary), `flat` its flattening with the removed vertex at the origin.
  struct Collapse {
    int removed = -1, kept = -1;
    bool open = false;
    std::vector<int> ring;
    std::vector<std::array<double, 2>> flat;
  };

 private:
  std::vector<Vec3> input_points_;
  Mesh base_;
  std::vector<int> source_;
  std::vector<Collapse> collapses_;
};

}  // namespace hwm
