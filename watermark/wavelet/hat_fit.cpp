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

std::vector<double> mean_curvature(const std::vector<Vec3>& points, const std::vector<Tri>& faces) {
  const size_t n = points.size();
  std::vector<Vec3> laplace(n);
  std::vector<double> area(n, 0.0);
  for (const Tri& f : faces) {
    const double a = norm(face_normal(points, f)) / 2;
    if (!(a > 0)) continue;
    for (int k = 0; k < 3; ++k) {
      // The angle at corner k weighs the opposite edge (i, j): cot = (u . v) / |u x v|.
      const int c = f[k], i = f[(k + 1) % 3], j = f[(k + 2) % 3];
      const Vec3 u = points[i] - points[c], v = points[j] - points[c];
      const double cot = dot(u, v) / (2 * a);
      laplace[i] += (points[j] - points[i]) * (cot / 2);
      laplace[j] += (points[i] - points[j]) * (cot / 2);
      area[c] += a / 3;
    }
  }
  const std::vector<Vec3> normal = vertex_normals(points, faces);
  std::vector<double> H(n, 0.0);
  // The Laplacian of the positions is -2 H n (outward n, H > 0 on a sphere).
  for (size_t v = 0; v < n; ++v)
    if (area[v] > 0) H[v] = -dot(laplace[v], normal[v]) / (2 * area[v]);
  return H;
}

namespace {

// The least-squares problem of fit_coarsest_moves: per vertex a row over its (up to three) coarsest edges'
// moves and the nuisance coefficients; the edges too little observed are erased (their move kept at 0).
class MoveFit {
 public:
  MoveFit(const Hierarchy& h, const std::vector<Vec3>& direction, const std::vector<double>& offset,
          const std::vector<std::uint8_t>& observed, const std::vector<std::vector<double>>& nuisance)
      : h_(h), direction_(direction), offset_(offset), observed_(observed), nuisance_(nuisance),
        ne_(static_cast<int>(h.details[h.num_levels()].edges.size())), nk_(static_cast<int>(nuisance.size())),
        nv_(h.levels[0].points.size()), hat_(hat_weights(h)), row_(nv_) {}

  // The rows, and which edges are erased: fewer than `min_observed` of their full weight seen.
  void build_rows(double min_observed, HatFit& fit) {
    const std::vector<Vec3> normal = vertex_normals(h_.levels[0].points, h_.levels[0].faces);
    std::vector<double> full(ne_, 0.0), seen(ne_, 0.0);  // full[e]: the weight the edge would have with every vertex seen
    for (size_t v = 0; v < nv_; ++v) {
      const Weights& w = hat_[v];
      for (int k = 0; k < w.n; ++k) {
        row_[v][k] = w.w[k] * dot(normal[v], direction_[w.edge[k]]);
        full[w.edge[k]] += row_[v][k] * row_[v][k];
        if (observed_[v]) seen[w.edge[k]] += row_[v][k] * row_[v][k];
      }
      fit.observed += observed_[v] != 0;
    }
    fit.erased.assign(ne_, 0);
    double mean_full = 0;
    for (int e = 0; e < ne_; ++e) {
      mean_full += full[e];
      fit.erased[e] = !(full[e] > 0) || seen[e] < min_observed * full[e];
    }
    mean_full /= std::max(1, ne_);
    ridge_ = 1e-9 * mean_full;
    erased_ = &fit.erased;
  }

  // The weighted normal equations, accumulated per vertex, solved. An erased edge keeps its move at 0 (its row
  // and column are the identity); a feature no observed vertex has (all 0) keeps its coefficient at 0.
  Eigen::VectorXd solve(const std::vector<double>& weight) const {
    const std::vector<std::uint8_t>& erased = *erased_;
    const int ne = ne_, nk = nk_, unknowns = ne_ + nk_;
    std::vector<double> rhs(unknowns, 0.0);
    std::vector<double> cross_terms(static_cast<size_t>(ne) * nk, 0.0), gram(static_cast<size_t>(nk) * nk, 0.0);
    std::vector<Eigen::Triplet<double>> triplets;
    for (size_t v = 0; v < nv_; ++v) {
      if (!observed_[v] || weight[v] == 0) continue;
      const Weights& w = hat_[v];
      const std::array<double, 3>& a = row_[v];
      const double c = weight[v];
      for (int k = 0; k < w.n; ++k) {
        if (erased[w.edge[k]]) continue;
        rhs[w.edge[k]] += c * a[k] * offset_[v];
        for (int q = 0; q < w.n; ++q)
          if (!erased[w.edge[q]]) triplets.emplace_back(w.edge[k], w.edge[q], c * a[k] * a[q]);
        for (int m = 0; m < nk; ++m) cross_terms[static_cast<size_t>(w.edge[k]) * nk + m] += c * a[k] * nuisance_[m][v];
      }
      for (int m = 0; m < nk; ++m) {
        rhs[ne + m] += c * nuisance_[m][v] * offset_[v];
        for (int q = 0; q < nk; ++q) gram[m * nk + q] += c * nuisance_[m][v] * nuisance_[q][v];
      }
    }
    for (int e = 0; e < ne; ++e) triplets.emplace_back(e, e, erased[e] ? 1.0 : ridge_);
    for (int m = 0; m < nk; ++m) {
      for (int e = 0; e < ne; ++e) {
        const double c = cross_terms[static_cast<size_t>(e) * nk + m];
        if (c == 0) continue;
        triplets.emplace_back(e, ne + m, c);
        triplets.emplace_back(ne + m, e, c);
      }
      for (int q = 0; q < nk; ++q) triplets.emplace_back(ne + m, ne + q, gram[m * nk + q]);
      triplets.emplace_back(ne + m, ne + m, gram[m * nk + m] > 0 ? 1e-9 * gram[m * nk + m] : 1.0);
    }
    Eigen::SparseMatrix<double> A(unknowns, unknowns);
    A.setFromTriplets(triplets.begin(), triplets.end());
    Eigen::VectorXd b(unknowns);
    for (int e = 0; e < ne; ++e) b[e] = erased[e] ? 0.0 : rhs[e];
    for (int m = 0; m < nk; ++m) b[ne + m] = rhs[ne + m];
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(A);
    if (solver.info() != Eigen::Success) throw Error("hat_fit: the normal system could not be factorised");
    return solver.solve(b);
  }

  // The observed vertices' residuals under `t` into `residual`; their magnitudes returned.
  std::vector<double> residuals(const Eigen::VectorXd& t, std::vector<double>& residual) const {
    std::vector<double> magnitude;
    for (size_t v = 0; v < nv_; ++v) {
      if (!observed_[v]) continue;
      const Weights& w = hat_[v];
      double r = -offset_[v];
      for (int k = 0; k < w.n; ++k) r += row_[v][k] * t[w.edge[k]];
      for (int m = 0; m < nk_; ++m) r += t[ne_ + m] * nuisance_[m][v];
      residual[v] = r;
      magnitude.push_back(std::abs(r));
    }
    return magnitude;
  }

  // The moves and coefficients of `t`, the fitted points, the RMS residual.
  void finish(const Eigen::VectorXd& t, const std::vector<double>& residual, HatFit& fit) const {
    fit.move.assign(t.data(), t.data() + ne_);
    fit.nuisance.assign(t.data() + ne_, t.data() + ne_ + nk_);
    fit.points = h_.levels[0].points;
    double sum2 = 0;
    for (size_t v = 0; v < nv_; ++v) {
      const Weights& w = hat_[v];
      Vec3 m;
      for (int k = 0; k < w.n; ++k) m += direction_[w.edge[k]] * (w.w[k] * fit.move[w.edge[k]]);
      fit.points[v] += m;
      if (observed_[v]) sum2 += residual[v] * residual[v];
    }
    fit.residual_rms = fit.observed ? std::sqrt(sum2 / fit.observed) : 0;
  }

 private:
  const Hierarchy& h_;
  const std::vector<Vec3>& direction_;
  const std::vector<double>& offset_;
  const std::vector<std::uint8_t>& observed_;
  const std::vector<std::vector<double>>& nuisance_;
  const int ne_, nk_;
  const size_t nv_;
  const std::vector<Weights> hat_;
  std::vector<std::array<double, 3>> row_;
  double ridge_ = 0;
  const std::vector<std::uint8_t>* erased_ = nullptr;
};

}  // namespace

HatFit fit_coarsest_moves(const Hierarchy& h, const std::vector<Vec3>& direction, const std::vector<double>& offset,
                          const std::vector<std::uint8_t>& observed, double min_observed,
                          const std::vector<std::vector<double>>& nuisance, int robust_passes) {
  const int J = h.num_levels();
  if (J < 1) throw ParameterError("fitting coarsest moves needs at least one level");
  const int ne = static_cast<int>(h.details[J].edges.size());
  const size_t nv = h.levels[0].points.size();
  if (static_cast<int>(direction.size()) != ne || offset.size() != nv || observed.size() != nv)
    throw ParameterError("fit_coarsest_moves: sizes do not match the hierarchy");
  for (const std::vector<double>& f : nuisance)
    if (f.size() != nv) throw ParameterError("fit_coarsest_moves: a nuisance feature does not match the hierarchy");
  HatFit fit;
  MoveFit problem(h, direction, offset, observed, nuisance);
  problem.build_rows(min_observed, fit);
  std::vector<double> weight(nv, 1.0), residual(nv, 0.0);
  Eigen::VectorXd t;
  for (int pass = 0; pass <= robust_passes; ++pass) {
    t = problem.solve(weight);
    std::vector<double> magnitude = problem.residuals(t, residual);
    if (pass == robust_passes || magnitude.empty()) break;
    // Huber weights at twice the robust spread (1.4826 MAD) for the next pass.
    std::nth_element(magnitude.begin(), magnitude.begin() + magnitude.size() / 2, magnitude.end());
    const double spread = 1.4826 * magnitude[magnitude.size() / 2];
    const double k = 2.0 * spread;
    for (size_t v = 0; v < nv; ++v)
      if (observed[v]) weight[v] = k > 0 && std::abs(residual[v]) > k ? k / std::abs(residual[v]) : 1.0;
  }
  problem.finish(t, residual, fit);
  return fit;
}

}  // namespace hwm
