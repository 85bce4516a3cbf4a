// Welding (mesh_io.h): the surface of a file whose vertices are copied along seams or not shared at all.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "core/error.h"
#include "io/mesh_io.h"

namespace hwm {

namespace {

// Exact: an open-addressing table over the coordinates' bit patterns (-0 equals 0), the first copy in file
// order keeps its index. With a tolerance, a grid of cells of that size: a vertex joins the earliest surface
// vertex within the tolerance among the 27 cells around it (file order decides, so the result is the same
// on every machine).
std::vector<int> weld_map_of(const std::vector<Vec3>& p, double tolerance, int& surface_count) {
  const size_t n = p.size();
  std::vector<int> to(n);
  surface_count = 0;
  if (tolerance > 0) {
    struct CellHash {
      size_t operator()(const std::array<long long, 3>& c) const {
        std::uint64_t h = 0x9e3779b97f4a7c15ULL;
        for (long long v : c) h = (h ^ static_cast<std::uint64_t>(v)) * 0xff51afd7ed558ccdULL, h ^= h >> 32;
        return static_cast<size_t>(h);
      }
    };
    std::unordered_map<std::array<long long, 3>, std::vector<int>, CellHash> cells;
    std::vector<int> first;  // surface vertex -> its file vertex
    const auto cell = [&](const Vec3& q) {
      return std::array<long long, 3>{static_cast<long long>(std::floor(q.x / tolerance)),
                                      static_cast<long long>(std::floor(q.y / tolerance)),
                                      static_cast<long long>(std::floor(q.z / tolerance))};
    };
    for (size_t i = 0; i < n; ++i) {
      const auto c = cell(p[i]);
      int best = -1;
      for (long long dx = -1; dx <= 1; ++dx)
        for (long long dy = -1; dy <= 1; ++dy)
          for (long long dz = -1; dz <= 1; ++dz) {
            const auto it = cells.find({c[0] + dx, c[1] + dy, c[2] + dz});
            if (it == cells.end()) continue;
            for (int s : it->second)
              if (norm(p[first[s]] - p[i]) <= tolerance && (best < 0 || s < best)) best = s;
          }
      if (best < 0) {
        best = surface_count++;
        first.push_back(static_cast<int>(i));
        cells[c].push_back(best);
      }
      to[i] = best;
    }
    return to;
  }
  size_t cap = 16;
  while (cap < 2 * n) cap <<= 1;
  std::vector<int> table(cap, -1);  // file vertex of the surface vertex in the slot
  const auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x == 0 ? 0.0 : x); };
  const auto same = [&](const Vec3& a, const Vec3& b) {
    return bits(a.x) == bits(b.x) && bits(a.y) == bits(b.y) && bits(a.z) == bits(b.z);
  };
  for (size_t i = 0; i < n; ++i) {
    std::uint64_t h = 0x9e3779b97f4a7c15ULL;
    for (double v : {p[i].x, p[i].y, p[i].z}) h = (h ^ bits(v)) * 0xff51afd7ed558ccdULL, h ^= h >> 29;
    size_t slot = static_cast<size_t>(h) & (cap - 1);
    while (table[slot] >= 0 && !same(p[table[slot]], p[i])) slot = (slot + 1) & (cap - 1);
    if (table[slot] < 0) {
      table[slot] = static_cast<int>(i);
      to[i] = surface_count++;
    } else {
      to[i] = to[table[slot]];
    }
  }
  return to;
}

}  // namespace

void weld_mesh(Mesh& m, const ReadOptions& opt) {
  if (m.colors.size() != m.points.size()) m.colors.clear();
  if (opt.report) opt.report->file_vertices = m.num_vertices();
  int surface = m.num_vertices();
  std::vector<int> to;
  if (opt.weld) to = weld_map_of(m.points, opt.weld_tolerance, surface);
  const auto identity = [&] {
    if (opt.weld_map) {
      opt.weld_map->resize(m.points.size());
      for (size_t i = 0; i < m.points.size(); ++i) (*opt.weld_map)[i] = static_cast<int>(i);
    }
  };
  if (surface == m.num_vertices()) {  // nothing to merge: the file's numbering is the surface's
    identity();
    return;
  }
  Mesh w;
  w.points.resize(surface);
  w.colors.resize(m.colors.empty() ? 0 : surface);
  std::vector<char> seen(surface, 0);
  for (size_t i = 0; i < m.points.size(); ++i) {
    const int s = to[i];
    if (seen[s]) continue;
    seen[s] = 1;
    w.points[s] = m.points[i];
    if (!w.colors.empty()) w.colors[s] = m.colors[i];
  }
  long long collapsed = 0;
  w.faces.reserve(m.faces.size());
  for (const Tri& t : m.faces) {
    const Tri f{to[t[0]], to[t[1]], to[t[2]]};
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) {
      ++collapsed;
      continue;
    }
    w.faces.push_back(f);
  }
  // Parts that only touch (a teapot's lid on its body, two parts sharing a rim) are copies too, but welded
  // they pinch into a non-manifold surface: a file that is a valid mesh as it is and that welding would make
  // invalid is read as it is (ReadReport::weld_refused says why).
  const auto problem = [](const Mesh& x) -> std::string {
    try {
      validate_mesh(x, "");
      return {};
    } catch (const Error& e) {
      std::string why = e.what();
      if (why.rfind(": ", 0) == 0) why = why.substr(2);
      return why;
    }
  };
  if (const std::string welded_problem = problem(w); !welded_problem.empty() && problem(m).empty()) {
    if (opt.report) opt.report->weld_refused = welded_problem;
    identity();
    return;
  }
  if (opt.report) {
    opt.report->welded_copies = m.num_vertices() - surface;
    opt.report->weld_collapsed = collapsed;
  }
  m.points = std::move(w.points);
  m.colors = std::move(w.colors);
  m.faces = std::move(w.faces);
  if (opt.weld_map) *opt.weld_map = std::move(to);
}

}  // namespace hwm
