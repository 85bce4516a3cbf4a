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
  // Copies and moves keep pointing at the table they own (an adopted table stays borrowed).
  Topology(const Topology& o) { *this = o; }
  Topology(Topology&& o) noexcept { *this = std::move(o); }
  Topology& operator=(const Topology& o) {
    if (this == &o) return *this;
    faces_ = o.faces_;
    own_opp_ = o.own_opp_;
    opp_ = o.opp_ == o.own_opp_.data() ? own_opp_.data() : o.opp_;
    nh_ = o.nh_;
    out_ = o.out_;
    return *this;
  }
  Topology& operator=(Topology&& o) noexcept {
    if (this == &o) return *this;
    const bool owned = o.opp_ == o.own_opp_.data();
    faces_ = o.faces_;
    own_opp_ = std::move(o.own_opp_);
    opp_ = owned ? own_opp_.data() : o.opp_;
    nh_ = o.nh_;
    out_ = std::move(o.out_);
    return *this;
  }
  // Builds the structure; returns the first issue found (kNone when the connectivity is a manifold
  // triangle mesh, possibly with boundary). With check_vertices, also finds non-manifold and isolated vertices.
  TopologyIssue build(const std::vector<Tri>& faces, int num_vertices, bool check_vertices = true);
  // build() in two steps, for a caller that starts on the opposite half-edges while the vertices are checked
  // (hwm embed's analysis): pair() runs the face and edge checks and fills opposites(); finish()
  // derives each vertex's outgoing half-edge and, with check_vertices, runs the per-vertex checks. finish()
  // reads neither the faces nor anything but this topology's own tables, and writes only out(). The issues
  // are build()'s, in its order.
  TopologyIssue pair(const std::vector<Tri>& faces, int num_vertices);
  TopologyIssue finish(bool check_vertices);
  const std::vector<int>& opposites() const { return own_opp_; }  // after pair() or build()
  std::vector<int> take_out() { return std::move(out_); }            // out() per vertex; unusable afterwards
  // The same structure over an opposite half-edge table that build() made for these faces (a Hierarchy keeps
  // level 0's): only the outgoing half-edge of each vertex is derived, as build() chooses it. The table is
  // borrowed, not copied: it must outlive this topology.
  void adopt(const std::vector<Tri>& faces, int num_vertices, const std::vector<int>& opposites);
  // The same with the outgoing half-edges too (out() of the topology that made the table), copied.
  void adopt(const std::vector<Tri>& faces, int num_vertices, const std::vector<int>& opposites,
             const std::vector<int>& outgoing);

  static int face_of(int h) { return h / 3; }
  static int next(int h) { return h - h % 3 + (h % 3 + 1) % 3; }
  static int prev(int h) { return h - h % 3 + (h % 3 + 2) % 3; }
  int from(int h) const { return (*faces_)[h / 3][h % 3]; }
  int to(int h) const { return (*faces_)[h / 3][(h % 3 + 1) % 3]; }
  int opp(int h) const { return opp_[h]; }
  int out(int v) const { return out_[v]; }  // for a boundary vertex, the outgoing boundary half-edge
  bool is_boundary_vertex(int v) const { return out_[v] >= 0 && opp_[out_[v]] < 0; }
  int num_vertices() const { return static_cast<int>(out_.size()); }
  int num_halfedges() const { return nh_; }
  // Moves the opposite half-edge table out (indexed by half-edge, -1 on the boundary; a copy of an adopted
  // one); the topology is unusable afterwards.
  std::vector<int> take_opposites() {
    if (own_opp_.data() == opp_) return std::move(own_opp_);
    return std::vector<int>(opp_, opp_ + nh_);
  }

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
  std::vector<int> own_opp_;   // built here, or empty when adopted
  const int* opp_ = nullptr;   // own_opp_'s or the adopted table's
  int nh_ = 0;
  std::vector<int> out_;
  // Between pair() and finish(): the corners of each vertex, grouped by vertex (CSR).
  struct Corner {
    int h, to, from;  // h: the outgoing half-edge (from this vertex to `to`); `from` -> this vertex is prev(h)
  };
  std::vector<int> corner_offset_;
  std::vector<Corner> corners_;
  TopologyIssue finish_vertices(bool check_vertices);
  void borrow(const std::vector<Tri>& faces, const std::vector<int>& opposites);  // adopt()'s table, as is
};

}  // namespace hwm
