#include "wavelet/level_stats.h"

#include <algorithm>

#include "core/mesh_stats.h"
#include "core/topology.h"

namespace hwm {

MeshStats mesh_stats(const Mesh& mesh, const Hierarchy& h) {
  MeshStats s;
  s.vertices = mesh.num_vertices();
  s.faces = mesh.num_faces();
  Topology topo;
  if (h.num_levels() >= 0 && h.levels[0].faces == mesh.faces) topo = level0_topology(h);
  else topo.build(mesh.faces, s.vertices, false);
  s.edges = topo.count_edges();
  s.boundary_loops = topo.count_boundary_loops();
  s.components = topo.count_components();
  const int chi = s.vertices - s.edges + s.faces;
  s.genus = (2 * s.components - s.boundary_loops - chi) / 2;
  s.bbox = bounding_box(mesh.points);
  s.levels = h.num_levels();
  s.semiregular = s.levels > 0;
  s.reason = h.stop_reason;
  // Level 0's edges in the order of their first half-edge, as unique_edges() lists them, from the
  // connectivity at hand (without a list per vertex).
  std::vector<std::array<int, 2>> edges0;
  edges0.reserve(static_cast<size_t>(s.edges));
  for (int he = 0; he < topo.num_halfedges(); ++he) {
    const int o = topo.opp(he);
    if (o >= 0 && o < he) continue;
    const int a = topo.from(he), b = topo.to(he);
    edges0.push_back({std::min(a, b), std::max(a, b)});
  }
  for (int j = 0; j <= s.levels; ++j) {
    LevelStats ls;
    ls.level = j;
    ls.vertices = static_cast<int>(h.levels[j].points.size());
    ls.faces = static_cast<int>(h.levels[j].faces.size());
    // Edges of level j >= 1 are exactly the WCV supports stored in details[j].
    const std::vector<std::array<int, 2>>& level_edges = j >= 1 ? h.details[j].edges : edges0;
    ls.edges = static_cast<int>(level_edges.size());
    ls.mean_edge_length = mean_edge_length(h.levels[j].points, level_edges);
    s.per_level.push_back(ls);
  }
  const Level& base = h.levels[s.levels];
  Topology bt;
  bt.build(base.faces, static_cast<int>(base.points.size()), false);
  std::vector<int> ring;
  for (int v = 0; v < static_cast<int>(base.points.size()); ++v) {
    ring.clear();
    bt.ring(v, ring);
    ++s.base_valence_histogram[static_cast<int>(ring.size())];
  }
  return s;
}

std::vector<VertexPlace> vertex_places(const Hierarchy& h) {
  std::vector<VertexPlace> out(h.levels.empty() ? 0 : h.levels[0].points.size());
  std::vector<int> to_input(out.size());  // level j vertex -> input vertex, from j = 0 upwards
  for (size_t i = 0; i < to_input.size(); ++i) to_input[i] = static_cast<int>(i);
  for (int j = 1; j <= h.num_levels(); ++j) {
    const DetailLevel& d = h.details[j];
    for (size_t e = 0; e < d.odd.size(); ++e) {
      VertexPlace& p = out[to_input[d.odd[e]]];
      p.level = j - 1;
      p.wcv_level = j;
      p.wcv_edge = static_cast<int>(e);
    }
    std::vector<int> next(d.even.size());
    for (size_t c = 0; c < d.even.size(); ++c) next[c] = to_input[d.even[c]];
    to_input = std::move(next);
  }
  for (int v : to_input) out[v] = {h.num_levels(), -1, -1};
  return out;
}

}  // namespace hwm
