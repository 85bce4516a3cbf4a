#include "wavelet/hat_fit.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <cmath>

#include "core/error.h"

namespace hwm {

namespace {

// Up to three (coarsest edge, weight) pairs per vertex: the edges of the coarsest face the vertex lies in.
struct Weights {
  int n = 0;
  std::array<int, 3> edge{};
  std::array<double, 3> w{};
  void add(int e, double x) {
    for (int k = 0; k < n; ++k)
      if (edge[k] == e) {
        w[k] += x;
        return;
      }
    if (n == 3) throw Error("hat_fit: a vertex under more than three coarsest edges (not a 1-to-4 hierarchy)");
    edge[n] = e, w[n] = x, ++n;
  }
};

std::vector<Weights> hat_weights(const Hierarchy& h) {
  const int J = h.num_levels();
  std::vector<Weights> coarse(h.levels[J].points.size());
  for (int j = J; j >= 1; --j) {
    const DetailLevel& d = h.details[j];
    std::vector<Weights> fine(h.levels[j - 1].points.size());
    for (size_t i = 0; i < d.even.size(); ++i) fine[d.even[i]] = coarse[i];
    for (size_t e = 0; e < d.edges.size(); ++e) {
      Weights& o = fine[d.odd[e]];
      for (int end = 0; end < 2; ++end) {
        const Weights& c = coarse[d.edges[e][end]];
        for (int k = 0; k < c.n; ++k) o.add(c.edge[k], 0.5 * c.w[k]);
      }
      if (j == J) o.add(static_cast<int>(e), 1.0);
    }
    coarse = std::move(fine);
  }
  return coarse;
}

}  // namespace

HatFit fit_coarsest_moves(const Hierarchy& h, const std::vector<Vec3>& direction, const std::vector<double>& offset,
                          const std::vector<std::uint8_t>& observed, double min_observed) {
  const int J = h.num_levels();
  if (J < 1) throw ParameterError("fitting coarsest moves needs at least one level");
  const int ne = static_cast<int>(h.details[J].edges.size());
  const size_t nv = h.levels[0].points.size();
  if (static_cast<int>(direction.size()) != ne || offset.size() != nv || observed.size() != nv)
    throw ParameterError("fit_coarsest_moves: sizes do not match the hierarchy");
  const std::vector<Weights> hat = hat_weights(h);
  const std::vector<Vec3> normal = vertex_normals(h.levels[0].points, h.levels[0].faces);

  // Normal equations, accumulated per vertex; full[e]: the weight the edge would have with every vertex seen.
  std::vector<double> full(ne, 0.0), seen(ne, 0.0), rhs(ne, 0.0);
  std::vector<Eigen::Triplet<double>> triplets;
  HatFit fit;
  for (size_t v = 0; v < nv; ++v) {
    const Weights& w = hat[v];
    std::array<double, 3> a{};
    for (int k = 0; k < w.n; ++k) {
      a[k] = w.w[k] * dot(normal[v], direction[w.edge[k]]);
      full[w.edge[k]] += a[k] * a[k];
    }
    if (!observed[v]) continue;
    ++fit.observed;
    for (int k = 0; k < w.n; ++k) {
      seen[w.edge[k]] += a[k] * a[k];
      rhs[w.edge[k]] += a[k] * offset[v];
      for (int q = 0; q < w.n; ++q) triplets.emplace_back(w.edge[k], w.edge[q], a[k] * a[q]);
    }
  }
  fit.erased.assign(ne, 0);
  double mean_full = 0;
  for (int e = 0; e < ne; ++e) mean_full += full[e];
  mean_full /= std::max(1, ne);
  const double ridge = 1e-9 * mean_full;
  for (int e = 0; e < ne; ++e) {
    fit.erased[e] = !(full[e] > 0) || seen[e] < min_observed * full[e];
    // An erased edge keeps its move at 0: its row and column become the identity.
    triplets.emplace_back(e, e, fit.erased[e] ? 1.0 : ridge);
  }
  std::erase_if(triplets, [&](const Eigen::Triplet<double>& t) {
    return t.row() != t.col() ? fit.erased[t.row()] || fit.erased[t.col()]
                              : fit.erased[t.row()] && t.value() != 1.0;
  });
  Eigen::SparseMatrix<double> A(ne, ne);
  A.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::VectorXd b(ne);
  for (int e = 0; e < ne; ++e) b[e] = fit.erased[e] ? 0.0 : rhs[e];
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
  if (solver.info() != Eigen::Success) throw Error("hat_fit: the normal system could not be factorised");
  const Eigen::VectorXd t = solver.solve(b);
  fit.move.assign(t.data(), t.data() + ne);

  fit.points = h.levels[0].points;
  double sum2 = 0;
  for (size_t v = 0; v < nv; ++v) {
    const Weights& w = hat[v];
    Vec3 m;
    for (int k = 0; k < w.n; ++k) m += direction[w.edge[k]] * (w.w[k] * fit.move[w.edge[k]]);
    fit.points[v] += m;
    if (observed[v]) {
      const double r = dot(normal[v], m) - offset[v];
      sum2 += r * r;
    }
  }
  fit.residual_rms = fit.observed ? std::sqrt(sum2 / fit.observed) : 0;
  return fit;
}

}  // namespace hwm
