// The Hierarchy's own operations (wavelet/lazy_wavelet.h): synthesis from the coarse points, WCVs and
// residuals, truncation to J levels, the mesh of a level, reanalysis of moved points, level 0's topology.
#include <string>
#include <utility>

#include "core/error.h"
#include "core/topology.h"
#include "wavelet/lazy_wavelet.h"
#include "wavelet/residual.h"

namespace hwm {

using wavelet_detail::add_residual;

Topology level0_topology(const Hierarchy& h) {
  Topology t;
  const Level& l = h.levels[0];
  if (h.opposites.size() == 3 * l.faces.size() && h.outgoing.size() == l.points.size())
    t.adopt(l.faces, static_cast<int>(l.points.size()), h.opposites, h.outgoing);
  else if (h.opposites.size() == 3 * l.faces.size()) t.adopt(l.faces, static_cast<int>(l.points.size()), h.opposites);
  else t.build(l.faces, static_cast<int>(l.points.size()), false);
  return t;
}

namespace {
// The odd point of edge e of `d` from the coarse points `cp`: midpoint, WCV, residual.
Vec3 odd_point(const DetailLevel& d, const std::vector<Vec3>& cp, int e) {
  const Vec3 w = midpoint(cp[d.edges[e][0]], cp[d.edges[e][1]]) + d.wcv[e];
  return add_residual(w, d.residual[e]);
}
}  // namespace

void Hierarchy::synthesize_step(int j) {
  const DetailLevel& d = details[j];
  const std::vector<Vec3>& cp = levels[j].points;
  std::vector<Vec3>& fp = levels[j - 1].points;
  const int nc = static_cast<int>(d.even.size());
  for (int i = 0; i < nc; ++i) fp[d.even[i]] = cp[i];
  const int ne = static_cast<int>(d.edges.size());
  for (int e = 0; e < ne; ++e) fp[d.odd[e]] = odd_point(d, cp, e);
}

void Hierarchy::synthesize_points(int j, const std::vector<int>& even, const std::vector<int>& odd) {
  const DetailLevel& d = details[j];
  const std::vector<Vec3>& cp = levels[j].points;
  std::vector<Vec3>& fp = levels[j - 1].points;
  for (int i : even) fp[d.even[i]] = cp[i];
  for (int e : odd) fp[d.odd[e]] = odd_point(d, cp, e);
}

void Hierarchy::synthesize(int from, int to) {
  for (int j = from; j > to; --j) synthesize_step(j);
}

void Hierarchy::truncate(int J) {
  if (J < 0 || J >= num_levels()) return;
  levels.resize(static_cast<size_t>(J) + 1);
  details.resize(static_cast<size_t>(J) + 1);
  if (choice_gap.size() > static_cast<size_t>(J) + 1) choice_gap.resize(static_cast<size_t>(J) + 1);
  stop_reason = "stopped at the requested maximum of " + std::to_string(J) + " levels";
}

Mesh Hierarchy::mesh(int level) const {
  Mesh m;
  m.points = levels[level].points;
  m.faces = levels[level].faces;
  return m;
}

void Hierarchy::reanalyze(std::vector<Vec3> points) {
  if (points.size() != levels[0].points.size())
    throw ParameterError("reanalysis needs " + std::to_string(levels[0].points.size()) + " points, got " +
                         std::to_string(points.size()));
  levels[0].points = std::move(points);
  for (int j = 1; j <= num_levels(); ++j) {
    DetailLevel& d = details[j];
    const std::vector<Vec3>& fine = levels[j - 1].points;
    std::vector<Vec3>& coarse = levels[j].points;
    for (size_t k = 0; k < d.even.size(); ++k) coarse[k] = fine[d.even[k]];
    for (size_t e = 0; e < d.edges.size(); ++e) {
      d.wcv[e] = fine[d.odd[e]] - midpoint(coarse[d.edges[e][0]], coarse[d.edges[e][1]]);
      d.residual[e] = Vec3{};
    }
  }
}

}  // namespace hwm
