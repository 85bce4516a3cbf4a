// Half-edge connectivity over an indexed triangle list: opposite half-edges, one outgoing half-edge per
// vertex and ordered one-rings. Half-edge h = 3 f + i runs from faces[f][i] to faces[f][(i + 1) % 3].
// Shared by validation, the lazy-wavelet analysis, mesh statistics, attacks and metrics.
#pragma once

#include <string>
#include <vector>

#include "core/mesh.h"

namespace hwm {

struct TopologyIssue {
  enum Kind { kNone, kIndexOutOfRange, kDegenerateFace, kNonManifoldEdge, kDuplicateDirectedEdge,
              kNonManifoldVertex, kIsolatedVertex };
  Kind kind = kNone;
  int face = -1, vertex = -1, other = -1;
  std::string describe() const;
};

class Topology {
 public:
  Topology() = default;
  // Builds the structure; returns the first issue found (kNone when the connectivity is a manifold
  // triangle mesh, possibly with boundary). With check_vertices, also finds non-manifold and isolated vertices.
  TopologyIssue build(const std::vector<Tri>& faces, int num_vertices, bool check_vertices = true);

  static int face_of(int h) { return h / 3; }
  static int next(int h) { return h - h % 3 + (h % 3 + 1) % 3; }
  static int prev(int h) { return h - h % 3 + (h % 3 + 2) % 3; }
  int from(int h) const { return (*faces_)[h / 3][h % 3]; }
  int to(int h) const { return (*faces_)[h / 3][(h % 3 + 1) % 3]; }
  int opp(int h) const { return opp_[h]; }
  int out(int v) const { return out_[v]; }  // for a boundary vertex, the outgoing boundary half-edge
  bool is_boundary_vertex(int v) const { return out_[v] >= 0 && opp_[out_[v]] < 0; }
  int num_vertices() const { return static_cast<int>(out_.size()); }
  int num_halfedges() const { return static_cast<int>(opp_.size()); }
  // Moves the opposite half-edge table out (indexed by half-edge, -1 on the boundary); the topology is
  // unusable afterwards.
  std::vector<int> take_opposites() { return std::move(opp_); }

  // Appends v's neighbours in fan order (for a boundary vertex, from one boundary neighbour to the other);
  // returns whether v is on the boundary.
  bool ring(int v, std::vector<int>& out) const;

  // Ordered one-rings of all vertices in CSR form.
  struct Rings {
    std::vector<int> offset;  // size V + 1
    std::vector<int> vertex;
    std::vector<unsigned char> boundary;
  };
  Rings rings() const;

  // Outgoing half-edges of all vertices in CSR form, in half-edge order (so a vertex's incident faces,
  // face_of of its half-edges, come in face order).
  struct Outgoing {
    std::vector<int> offset;  // size V + 1
    std::vector<int> halfedge;
  };
  Outgoing outgoing() const;

  int count_boundary_loops() const;
  int count_components() const;
  int count_edges() const;

 private:
  const std::vector<Tri>* faces_ = nullptr;
  std::vector<int> opp_;
  std::vector<int> out_;
};

}  // namespace hwm
