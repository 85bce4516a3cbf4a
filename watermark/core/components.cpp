#include "core/components.h"

#include <algorithm>

namespace hwm {

std::vector<int> vertex_components(const Mesh& mesh) {
  std::vector<int> parent(mesh.num_vertices());
  for (int i = 0; i < mesh.num_vertices(); ++i) parent[i] = i;
  const auto root = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const Tri& t : mesh.faces)
    for (int k = 1; k < 3; ++k) {
      const int a = root(t[0]), b = root(t[k]);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  for (int i = 0; i < mesh.num_vertices(); ++i) parent[i] = root(i);
  return parent;
}

}  // namespace hwm
