#include "core/mesh_diagnosis.h"

#include <algorithm>
#include <numeric>

namespace hwm {

namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

template <class T>
void keep_example(std::vector<T>& examples, const T& value) {
  if (static_cast<int>(examples.size()) < MeshDiagnosis::kExamples) examples.push_back(value);
}

std::string join_ids(const std::vector<int>& ids) {
  std::string s;
  for (int id : ids) s += (s.empty() ? "" : ", ") + std::to_string(id);
  return s;
}

std::string join_edges(const std::vector<std::array<int, 2>>& edges) {
  std::string s;
  for (const auto& e : edges) s += (s.empty() ? "(" : ", (") + std::to_string(e[0]) + ", " + std::to_string(e[1]) + ")";
  return s;
}

std::string count_of(int n, const std::string& one, const std::string& many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

// Faces whose indices are all in range and distinct (`good`) take part in the edge analysis; the others are
// degenerate. Vertices no face uses are isolated.
void check_faces(const Mesh& mesh, MeshDiagnosis& d, std::vector<unsigned char>& good, std::vector<unsigned char>& used) {
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  good.assign(nf, 1);
  used.assign(nv, 0);
  for (int f = 0; f < nf; ++f) {
    const Tri& t = mesh.faces[f];
    for (int v : t)
      if (v < 0 || v >= nv) good[f] = 0;
    if (!good[f]) {
      ++d.degenerate_faces;
      keep_example(d.degenerate_face_examples, f);
      continue;
    }
    for (int v : t) used[v] = 1;
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      good[f] = 0;
      ++d.degenerate_faces;
      keep_example(d.degenerate_face_examples, f);
    }
  }
  for (int v = 0; v < nv; ++v)
    if (!used[v]) {
      ++d.isolated_vertices;
      keep_example(d.isolated_examples, v);
    }
}

// Duplicate faces: the same sorted vertex triple.
int count_duplicate_faces(const Mesh& mesh, const std::vector<unsigned char>& good) {
  std::vector<std::pair<Tri, int>> keys;
  keys.reserve(mesh.faces.size());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    if (!good[f]) continue;
    Tri t = mesh.faces[f];
    std::sort(t.begin(), t.end());
    keys.push_back({t, f});
  }
  std::sort(keys.begin(), keys.end());
  int n = 0;
  for (size_t i = 1; i < keys.size(); ++i)
    if (keys[i].first == keys[i - 1].first) ++n;
  return n;
}

// Every half-edge of a good face keyed by its undirected edge, grouped by sorting.
struct HalfEdge {
  int a, b;  // a < b
  int face, corner;
  bool forward;  // runs a -> b in its face
  bool operator<(const HalfEdge& o) const { return a != o.a ? a < o.a : b != o.b ? b < o.b : face < o.face; }
};

std::vector<HalfEdge> sorted_half_edges(const Mesh& mesh, const std::vector<unsigned char>& good) {
  std::vector<HalfEdge> hes;
  hes.reserve(3 * mesh.faces.size());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    if (!good[f]) continue;
    const Tri& t = mesh.faces[f];
    for (int i = 0; i < 3; ++i) {
      const int u = t[i], w = t[(i + 1) % 3];
      hes.push_back({std::min(u, w), std::max(u, w), f, i, u < w});
    }
  }
  std::sort(hes.begin(), hes.end());
  return hes;
}

// The edges: boundary, non-manifold and inconsistently oriented ones counted; the corners (3 f + i) of one
// vertex joined in `corners` when their faces share a two-face edge at that vertex (a vertex with more than
// one group of corners has more than one fan); the boundary edges joined into loops in `boundary_graph`.
void classify_edges(const Mesh& mesh, const std::vector<HalfEdge>& hes, MeshDiagnosis& d, UnionFind& corners,
                    UnionFind& boundary_graph, std::vector<unsigned char>& on_boundary) {
  auto corner_of = [&](int f, int v) {
    const Tri& t = mesh.faces[f];
    return 3 * f + (t[0] == v ? 0 : t[1] == v ? 1 : 2);
  };
  for (size_t i = 0; i < hes.size();) {
    size_t j = i;
    while (j < hes.size() && hes[j].a == hes[i].a && hes[j].b == hes[i].b) ++j;
    const int n = static_cast<int>(j - i);
    const int a = hes[i].a, b = hes[i].b;
    ++d.edges;
    if (n == 1) {
      ++d.boundary_edges;
      boundary_graph.unite(a, b);
      on_boundary[a] = on_boundary[b] = 1;
    } else if (n > 2) {
      ++d.non_manifold_edges;
      keep_example(d.non_manifold_edge_examples, {a, b});
    } else {
      if (hes[i].forward == hes[i + 1].forward) {
        ++d.inconsistent_edges;
        keep_example(d.inconsistent_edge_examples, {a, b});
      }
      const int f = hes[i].face, g = hes[i + 1].face;
      corners.unite(corner_of(f, a), corner_of(g, a));
      corners.unite(corner_of(f, b), corner_of(g, b));
    }
    i = j;
  }
}

// Vertices whose corners form more than one fan.
void count_non_manifold_vertices(const Mesh& mesh, const std::vector<unsigned char>& good, UnionFind& corners,
                                 MeshDiagnosis& d) {
  const int nv = mesh.num_vertices();
  std::vector<int> first_root(nv, -1);
  std::vector<unsigned char> flagged(nv, 0);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    if (!good[f]) continue;
    for (int i = 0; i < 3; ++i) {
      const int v = mesh.faces[f][i];
      const int r = corners.find(3 * f + i);
      if (first_root[v] < 0) first_root[v] = r;
      else if (first_root[v] != r && !flagged[v]) flagged[v] = 1;
    }
  }
  for (int v = 0; v < nv; ++v)
    if (flagged[v]) {
      ++d.non_manifold_vertices;
      keep_example(d.non_manifold_vertex_examples, v);
    }
}

}  // namespace

MeshDiagnosis diagnose_mesh(const Mesh& mesh) {
  MeshDiagnosis d;
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  d.vertices = nv;
  d.faces = nf;
  for (int v = 0; v < nv; ++v)
    if (!is_finite(mesh.points[v])) ++d.non_finite_vertices;
  std::vector<unsigned char> good, used;
  check_faces(mesh, d, good, used);
  d.duplicate_faces = count_duplicate_faces(mesh, good);
  UnionFind corners(3 * nf), boundary_graph(nv);
  std::vector<unsigned char> on_boundary(nv, 0);
  classify_edges(mesh, sorted_half_edges(mesh, good), d, corners, boundary_graph, on_boundary);
  count_non_manifold_vertices(mesh, good, corners, d);
  // Components (of the used vertices) and boundary loops.
  UnionFind parts(nv);
  for (int f = 0; f < nf; ++f)
    if (good[f]) {
      parts.unite(mesh.faces[f][0], mesh.faces[f][1]);
      parts.unite(mesh.faces[f][0], mesh.faces[f][2]);
    }
  for (int v = 0; v < nv; ++v) {
    if (used[v] && parts.find(v) == v) ++d.components;
    if (on_boundary[v] && boundary_graph.find(v) == v) ++d.boundary_loops;
  }
  return d;
}

std::vector<std::string> MeshDiagnosis::problems() const {
  std::vector<std::string> p;
  if (vertices == 0) p.push_back("no vertices");
  else if (faces == 0) p.push_back("no faces: " + count_of(vertices, "vertex", "vertices") + " only (a point cloud or polylines)");
  if (non_finite_vertices > 0)
    p.push_back(count_of(non_finite_vertices, "vertex has", "vertices have") + " a NaN or infinite coordinate");
  if (degenerate_faces > 0)
    p.push_back(count_of(degenerate_faces, "degenerate face", "degenerate faces") +
                " (a vertex repeated), e.g. face " + join_ids(degenerate_face_examples));
  if (duplicate_faces > 0)
    p.push_back(count_of(duplicate_faces, "face repeats", "faces repeat") + " an earlier face's three vertices");
  if (non_manifold_edges > 0)
    p.push_back(count_of(non_manifold_edges, "non-manifold edge", "non-manifold edges") +
                " (more than two faces), e.g. " + join_edges(non_manifold_edge_examples));
  if (inconsistent_edges > 0)
    p.push_back(count_of(inconsistent_edges, "edge", "edges") +
                " between inconsistently oriented faces, e.g. " + join_edges(inconsistent_edge_examples));
  if (non_manifold_vertices > 0)
    p.push_back(count_of(non_manifold_vertices, "non-manifold vertex", "non-manifold vertices") +
                " (faces in more than one fan), e.g. " + join_ids(non_manifold_vertex_examples));
  if (isolated_vertices > 0 && faces > 0)
    p.push_back(count_of(isolated_vertices, "isolated vertex", "isolated vertices") + " (in no face), e.g. " +
                join_ids(isolated_examples));
  return p;
}

}  // namespace hwm
