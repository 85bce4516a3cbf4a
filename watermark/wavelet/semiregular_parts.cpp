// Which part of a mesh is semiregular (wavelet/lazy_wavelet.h): whether the whole mesh has a level at all (a
// glTF primitive's filter), and the largest connected component that has (a marked model merged into a scene).
#include <algorithm>
#include <map>

#include "core/components.h"
#include "core/error.h"
#include "wavelet/lazy_wavelet.h"

namespace hwm {

bool has_semiregular_levels(const Mesh& mesh) {
  try {
    validate_mesh(mesh, "primitive");
    AnalysisOptions o;
    o.max_levels = 1;  // one level decides; the analysis stops there
    return analyze(mesh, o).num_levels() >= 1;
  } catch (const Error&) {
    return false;
  }
}

Hierarchy analyze_largest_component(const Mesh& mesh, const AnalysisOptions& options, std::vector<int>& component,
                                    int& components) {
  const int n = mesh.num_vertices();
  const std::vector<int> label = vertex_components(mesh);
  std::map<int, int> faces_of;  // component -> faces
  for (const Tri& t : mesh.faces) ++faces_of[label[t[0]]];
  components = static_cast<int>(faces_of.size());
  component.clear();
  Hierarchy none;
  none.levels.push_back(Level{});
  none.stop_reason = "no component of the mesh is semiregular";
  if (components < 2) return none;
  std::vector<std::pair<int, int>> order(faces_of.begin(), faces_of.end());  // (label, faces), largest first, label breaks ties
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  for (const auto& [id, count] : order) {
    if (count < 8) break;  // the smallest subdivided mesh (a tetrahedron split once) has 16 faces
    // Level 0 keeps the mesh's vertex order within the component.
    std::vector<int> vertices, index(n, -1);
    for (int v = 0; v < n; ++v)
      if (label[v] == id) index[v] = static_cast<int>(vertices.size()), vertices.push_back(v);
    Mesh part;
    for (int v : vertices) part.points.push_back(mesh.points[v]);
    for (const Tri& t : mesh.faces)
      if (label[t[0]] == id) part.faces.push_back({index[t[0]], index[t[1]], index[t[2]]});
    try {
      validate_mesh(part, "component");
    } catch (const Error&) {
      continue;
    }
    Hierarchy h = analyze(std::move(part), options);
    if (h.num_levels() >= 1) {
      component = std::move(vertices);
      return h;
    }
  }
  return none;
}

}  // namespace hwm
