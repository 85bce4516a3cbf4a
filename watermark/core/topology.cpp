#include "core/topology.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <numeric>

namespace hwm {

std::string TopologyIssue::describe() const {
  switch (kind) {
    case kNone: return "no problem";
    case kIndexOutOfRange:
      return "face " + std::to_string(face) + " references vertex " + std::to_string(vertex) + ", which does not exist";
    case kDegenerateFace: return "face " + std::to_string(face) + " repeats vertex " + std::to_string(vertex);
    case kNonManifoldEdge:
      return "non-manifold: edge (" + std::to_string(vertex) + ", " + std::to_string(other) +
             ") has more than two faces (first at face " + std::to_string(face) + ")";
    case kDuplicateDirectedEdge:
      return "non-manifold or inconsistently oriented: edge (" + std::to_string(vertex) + ", " +
             std::to_string(other) + ") is used twice in the same direction (face " + std::to_string(face) + ")";
    case kNonManifoldVertex:
      return "non-manifold: the faces around vertex " + std::to_string(vertex) + " form more than one fan";
    case kIsolatedVertex: return "vertex " + std::to_string(vertex) + " is isolated (in no face)";
  }
  return "unknown problem";
}

TopologyIssue Topology::build(const std::vector<Tri>& faces, int nv, bool check_vertices) {
  const TopologyIssue issue = pair(faces, nv);
  if (issue.kind != TopologyIssue::kNone) return issue;
  return finish(check_vertices);
}

TopologyIssue Topology::pair(const std::vector<Tri>& faces, int nv) {
  faces_ = &faces;
  corner_offset_.clear();
  corners_.clear();
  const int nf = static_cast<int>(faces.size());
  const int nh = 3 * nf;
  TopologyIssue issue;
  for (int f = 0; f < nf; ++f) {
    for (int i = 0; i < 3; ++i) {
      const int v = faces[f][i];
      if (v < 0 || v >= nv) return {TopologyIssue::kIndexOutOfRange, f, v, -1};
    }
    if (faces[f][0] == faces[f][1] || faces[f][0] == faces[f][2])
      return {TopologyIssue::kDegenerateFace, f, faces[f][0], -1};
    if (faces[f][1] == faces[f][2]) return {TopologyIssue::kDegenerateFace, f, faces[f][1], -1};
  }
  // The corners of each vertex grouped by vertex (CSR), each with the vertices after and before it in its
  // face. Both half-edges of an edge (a, b) meet at a: the outgoing a -> b of one corner and the incoming
  // b -> a of another, so every opposite is found inside a's own short contiguous list.
  std::vector<int>& offset = corner_offset_;
  offset.assign(nv + 1, 0);
  for (const Tri& t : faces) {
    ++offset[t[0] + 1];
    ++offset[t[1] + 1];
    ++offset[t[2] + 1];
  }
  std::partial_sum(offset.begin(), offset.end(), offset.begin());
  std::vector<Corner>& list = corners_;
  list.resize(nh);
  {
    std::vector<int> fill(offset.begin(), offset.end() - 1);
    for (int f = 0; f < nf; ++f) {
      const Tri& t = faces[f];
      list[fill[t[0]]++] = {3 * f, t[1], t[2]};
      list[fill[t[1]]++] = {3 * f + 1, t[2], t[0]};
      list[fill[t[2]]++] = {3 * f + 2, t[0], t[1]};
    }
  }
  own_opp_.assign(nh, -1);
  opp_ = own_opp_.data();
  nh_ = nh;
  // Each vertex pairs the half-edges of its own list (distinct entries of opp_), so blocks of vertices run in
  // parallel; the issue reported is the first in vertex order, as a sequential scan finds it.
  const int blocks = (nv + 4095) / 4096;
  std::vector<TopologyIssue> block_issue(blocks);
  tbb::parallel_for(0, blocks, [&](int bi) {
    const int a_end = std::min(nv, (bi + 1) * 4096);
    for (int a = bi * 4096; a < a_end; ++a) {
      const int begin = offset[a], end = offset[a + 1];
      for (int k = begin; k < end; ++k) {
        const int b = list[k].to, h = list[k].h;
        for (int q = begin; q < k; ++q) {
          if (list[q].to != b) continue;
          // Two a -> b half-edges: more than two faces on the edge, or two faces oriented inconsistently.
          int faces_on_edge = 0;
          for (int r = begin; r < end; ++r) faces_on_edge += (list[r].to == b) + (list[r].from == b);
          block_issue[bi] = {faces_on_edge > 2 ? TopologyIssue::kNonManifoldEdge : TopologyIssue::kDuplicateDirectedEdge,
                             list[q].h / 3, a, b};
          return;
        }
        // A second incoming b -> a would be a duplicate directed edge at b, reported when b is scanned.
        int q = begin;
        while (q < end && list[q].from != b) ++q;
        own_opp_[h] = q < end ? prev(list[q].h) : -1;
      }
    }
  });
  for (const TopologyIssue& i : block_issue)
    if (i.kind != TopologyIssue::kNone) return i;
  return issue;
}

TopologyIssue Topology::finish(bool check_vertices) {
  const TopologyIssue issue = finish_vertices(check_vertices);
  std::vector<int>().swap(corner_offset_);
  std::vector<Corner>().swap(corners_);
  return issue;
}

TopologyIssue Topology::finish_vertices(bool check_vertices) {
  const std::vector<int>& offset = corner_offset_;
  const std::vector<Corner>& list = corners_;
  const int nv = offset.empty() ? 0 : static_cast<int>(offset.size()) - 1;  // empty unless pair() succeeded
  TopologyIssue issue;
  out_.assign(nv, -1);
  for (int v = 0; v < nv; ++v) {
    int boundary_count = 0;
    for (int k = offset[v]; k < offset[v + 1]; ++k) {
      const int h = list[k].h;
      if (opp_[h] < 0) {
        ++boundary_count;
        out_[v] = h;
      }
    }
    if (out_[v] < 0 && offset[v] < offset[v + 1]) out_[v] = list[offset[v]].h;
    if (!check_vertices) continue;
    if (offset[v] == offset[v + 1]) return {TopologyIssue::kIsolatedVertex, -1, v, -1};
    if (boundary_count > 1) return {TopologyIssue::kNonManifoldVertex, -1, v, -1};
    // One fan must reach every outgoing half-edge of v.
    int visited = 0;
    const int start = out_[v];
    int h = start;
    do {
      ++visited;
      h = opp_[prev(h)];
    } while (h >= 0 && h != start && visited <= offset[v + 1] - offset[v]);
    if (visited != offset[v + 1] - offset[v]) return {TopologyIssue::kNonManifoldVertex, -1, v, -1};
  }
  return issue;
}

void Topology::borrow(const std::vector<Tri>& faces, const std::vector<int>& opposites) {
  faces_ = &faces;
  own_opp_.clear();
  opp_ = opposites.data();
  nh_ = static_cast<int>(opposites.size());
}

void Topology::adopt(const std::vector<Tri>& faces, int nv, const std::vector<int>& opposites,
                     const std::vector<int>& outgoing) {
  borrow(faces, opposites);
  out_.assign(outgoing.begin(), outgoing.begin() + nv);
}

void Topology::adopt(const std::vector<Tri>& faces, int nv, const std::vector<int>& opposites) {
  borrow(faces, opposites);
  // As build(): the boundary half-edge of a boundary vertex (the last in half-edge order, on a manifold the
  // only one), otherwise the first outgoing half-edge in half-edge order.
  out_.assign(nv, -1);
  for (int h = 0; h < nh_; ++h) {
    const int v = faces[h / 3][h % 3];
    if (opp_[h] < 0 || out_[v] < 0) out_[v] = h;
  }
}

bool Topology::ring(int v, std::vector<int>& out) const {
  const int start = out_[v];
  if (start < 0) return false;
  const bool boundary = opp_[start] < 0;
  int h = start;
  while (true) {
    out.push_back(to(h));
    const int p = prev(h);
    const int n = opp_[p];
    if (n < 0) {
      out.push_back(from(p));  // last neighbour of a boundary fan
      break;
    }
    if (n == start) break;
    h = n;
  }
  return boundary;
}

Topology::Rings Topology::rings() const {
  Rings r;
  const int nv = num_vertices();
  r.offset.resize(nv + 1);
  r.boundary.resize(nv);
  r.vertex.reserve(nh_ + nv);
  for (int v = 0; v < nv; ++v) {
    r.offset[v] = static_cast<int>(r.vertex.size());
    r.boundary[v] = ring(v, r.vertex) ? 1 : 0;
  }
  r.offset[nv] = static_cast<int>(r.vertex.size());
  return r;
}

Topology::Outgoing Topology::outgoing() const {
  Outgoing o;
  const int nv = num_vertices(), nh = num_halfedges();
  o.offset.assign(nv + 1, 0);
  o.halfedge.resize(nh);
  for (int h = 0; h < nh; ++h) ++o.offset[from(h) + 1];
  std::partial_sum(o.offset.begin(), o.offset.end(), o.offset.begin());
  std::vector<int> fill(o.offset.begin(), o.offset.end() - 1);
  for (int h = 0; h < nh; ++h) o.halfedge[fill[from(h)]++] = h;
  return o;
}

int Topology::count_boundary_loops() const {
  std::vector<unsigned char> seen(nh_, 0);
  int loops = 0;
  for (int h = 0; h < num_halfedges(); ++h) {
    if (opp_[h] >= 0 || seen[h]) continue;
    ++loops;
    // Walk the boundary: from the end of h, the next boundary half-edge is the last of that vertex's fan.
    int g = h;
    while (!seen[g]) {
      seen[g] = 1;
      int n = next(g);
      while (opp_[n] >= 0) n = next(opp_[n]);
      g = n;
    }
  }
  return loops;
}

int Topology::count_components() const {
  const int nv = num_vertices();
  std::vector<int> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const Tri& t : *faces_) {
    parent[find(t[1])] = find(t[0]);
    parent[find(t[2])] = find(t[0]);
  }
  int c = 0;
  for (int v = 0; v < nv; ++v)
    if (find(v) == v && out_[v] >= 0) ++c;
  return c;
}

int Topology::count_edges() const {
  int interior = 0, boundary = 0;
  for (int h = 0; h < num_halfedges(); ++h) (opp_[h] < 0 ? boundary : interior)++;
  return interior / 2 + boundary;
}

}  // namespace hwm
