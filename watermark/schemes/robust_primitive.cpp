#include "schemes/robust_primitive.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>

#include "core/error.h"
#include "core/topology.h"

namespace hwm {

int auto_smoothing_rings(int levels) { return levels >= 4 ? (3 << (levels - 1)) / 8 : 0; }

namespace {

// Index in level 0 of vertex i of level j (the lazy wavelet keeps every coarse vertex as an even one).
int dense_index(const Hierarchy& h, int j, int i) {
  for (int k = j; k >= 1; --k) i = h.details[k].even[i];
  return i;
}

// Sparse values over one level's vertices, reset by the touched list.
struct Sparse {
  std::vector<double> value;
  std::vector<int> touched;
  void add(int v, double x) {
    if (value[v] == 0) touched.push_back(v);
    value[v] += x;
  }
  void clear() {
    for (int v : touched) value[v] = 0;
    touched.clear();
  }
};

}  // namespace

SmoothedPrimitive::SmoothedPrimitive(const Hierarchy& h, int rings) : rings_(rings) {
  const int J = h.num_levels();
  if (J < 1) throw NotSemiregularError("the smoothed robust primitive needs at least one subdivision level");
  if (rings < 1) throw ParameterError("the smoothed robust primitive needs at least one ring");
  grow_balls(h, make_keys(h));
  compute_gains(h, pull_back_balls(h));
}

// Keys: the dense vertices of the odd points and ends of the coarsest edges (keys_ per edge); returns each
// key's dense vertex.
std::vector<int> SmoothedPrimitive::make_keys(const Hierarchy& h) {
  const int J = h.num_levels();
  const DetailLevel& d = h.details[J];
  const int n = static_cast<int>(d.edges.size());
  const int v0 = static_cast<int>(h.levels[0].points.size());
  std::vector<int> key_of(v0, -1), key_vertex;
  auto key = [&](int dense) {
    if (key_of[dense] < 0) key_of[dense] = static_cast<int>(key_vertex.size()), key_vertex.push_back(dense);
    return key_of[dense];
  };
  keys_.resize(n);
  for (int e = 0; e < n; ++e)
    keys_[e] = {key(dense_index(h, J - 1, d.odd[e])), key(dense_index(h, J, d.edges[e][0])),
                key(dense_index(h, J, d.edges[e][1]))};
  return key_vertex;
}

// Each key's ball of `rings` rings (ball_offset_, ball_vertex_), and every ball vertex once (dense_).
void SmoothedPrimitive::grow_balls(const Hierarchy& h, const std::vector<int>& key_vertex) {
  const int v0 = static_cast<int>(h.levels[0].points.size());
  const int rings = rings_;
  const Topology topo = level0_topology(h);
  // Only the balls' vertices need their one-rings: each is taken from the topology when first reached (in
  // the fan order rings() gives, so the balls' order and the means' sums are unchanged).
  std::vector<int> ring_offset(v0, -1), ring_size(v0, 0), ring_store;
  std::vector<int> scratch;
  auto ring_of = [&](int u) {
    if (ring_offset[u] < 0) {
      scratch.clear();
      topo.ring(u, scratch);
      ring_offset[u] = static_cast<int>(ring_store.size());
      ring_size[u] = static_cast<int>(scratch.size());
      ring_store.insert(ring_store.end(), scratch.begin(), scratch.end());
    }
    return std::pair<int, int>{ring_offset[u], ring_offset[u] + ring_size[u]};
  };
  std::vector<int> stamp(v0, -1);
  ball_offset_.assign(1, 0);
  for (size_t k = 0; k < key_vertex.size(); ++k) {
    const size_t begin = ball_vertex_.size();
    ball_vertex_.push_back(key_vertex[k]);
    stamp[key_vertex[k]] = static_cast<int>(k);
    size_t front = begin;
    for (int r = 0; r < rings; ++r) {
      const size_t end = ball_vertex_.size();
      for (size_t i = front; i < end; ++i) {
        const int u = ball_vertex_[i];
        const auto [q0, q1] = ring_of(u);
        for (int q = q0; q < q1; ++q) {
          const int w = ring_store[q];
          if (stamp[w] != static_cast<int>(k)) stamp[w] = static_cast<int>(k), ball_vertex_.push_back(w);
        }
      }
      front = end;
    }
    ball_offset_.push_back(static_cast<int>(ball_vertex_.size()));
  }
  // Every ball vertex once, increasing: the vertices some ball stamped.
  for (int v = 0; v < v0; ++v)
    if (stamp[v] >= 0) dense_.push_back(v);

}

  // Gains from the hat function of each odd vertex: 1 at the odd vertex of level J - 1, then each finer
  // level's odd vertices take the mean of their edge's ends (the midpoint prediction), down to level 0; an
  // edge's gain is the hat's mean over its odd vertex's ball less the mean of its means over the ends' balls.
  // The sum of a hat over a ball is the ball pulled back to level J - 1 by the transpose of that prediction,
  // read at the odd vertex: each key's ball is pulled back once (its support shrinks fourfold per level)
  // instead of each edge's hat being spread over the whole of level 0. Every value on the way is a
  // dyadic fraction and every sum exact, so the gains are the spread hats' to the bit.
std::vector<std::vector<std::pair<int, double>>> SmoothedPrimitive::pull_back_balls(const Hierarchy& h) const {
  const int J = h.num_levels();
  std::vector<std::vector<int>> role(J);  // per level j >= 1, per vertex of level j - 1: its coarse index, or -2 - edge
  for (int j = 1; j < J; ++j) {
    const DetailLevel& dj = h.details[j];
    role[j].assign(h.levels[j - 1].points.size(), -1);
    for (size_t u = 0; u < dj.even.size(); ++u) role[j][dj.even[u]] = static_cast<int>(u);
    for (size_t f = 0; f < dj.odd.size(); ++f) role[j][dj.odd[f]] = -2 - static_cast<int>(f);
  }
  const int nk = static_cast<int>(ball_offset_.size()) - 1;
  std::vector<std::vector<std::pair<int, double>>> pulled(nk);  // per key: level J - 1's nonzero values
  tbb::enumerable_thread_specific<std::vector<Sparse>> levels_scratch([&] {
    std::vector<Sparse> g(J);
    for (int j = 0; j < J; ++j) g[j].value.assign(h.levels[j].points.size(), 0.0);
    return g;
  });
  // Each key at once, each thread with its own sparse levels (about 11 bytes per input vertex each: two
  // threads at most).
  tbb::task_arena two(std::min(2, tbb::this_task_arena::max_concurrency()));
  two.execute([&] {
  tbb::parallel_for(tbb::blocked_range<int>(0, nk, 16), [&](const tbb::blocked_range<int>& range) {
    std::vector<Sparse>& g = levels_scratch.local();
    for (int k = range.begin(); k < range.end(); ++k) {
      for (int q = ball_offset_[k]; q < ball_offset_[k + 1]; ++q) g[0].add(ball_vertex_[q], 1.0);
      for (int j = 1; j < J; ++j) {
        const DetailLevel& dj = h.details[j];
        for (int v : g[j - 1].touched) {
          const double x = g[j - 1].value[v];
          const int r = role[j][v];
          if (r == -1) continue;  // in no 1-to-4 group of level j: no hat reaches it (none in a full analysis)
          if (r >= 0) {
            g[j].add(r, x);
          } else {
            const auto& ends = dj.edges[-2 - r];
            g[j].add(ends[0], x / 2);
            g[j].add(ends[1], x / 2);
          }
        }
        g[j - 1].clear();
      }
      for (int v : g[J - 1].touched) pulled[k].emplace_back(v, g[J - 1].value[v]);
      g[J - 1].clear();
    }
  });
  });
  return pulled;
}

// An edge's gain from the pulled-back balls of its three keys, and the mean gain.
void SmoothedPrimitive::compute_gains(const Hierarchy& h, const std::vector<std::vector<std::pair<int, double>>>& pulled) {
  const DetailLevel& d = h.details[h.num_levels()];
  const int n = static_cast<int>(d.edges.size());
  gain_.resize(n);
  for (int e = 0; e < n; ++e) {
    double m[3];
    for (int s = 0; s < 3; ++s) {
      const int k = keys_[e][s];
      double sum = 0;
      for (const auto& [v, x] : pulled[k])
        if (v == d.odd[e]) sum = x;
      m[s] = sum / (ball_offset_[k + 1] - ball_offset_[k]);
    }
    gain_[e] = m[0] - (m[1] + m[2]) / 2;
  }
  std::vector<double> sorted = gain_;
  std::sort(sorted.begin(), sorted.end());
  double sum = 0;
  for (double g : sorted) sum += g;
  mean_gain_ = n > 0 ? sum / n : 1;
}

std::vector<Vec3> SmoothedPrimitive::vectors(const std::vector<Vec3>& dense) const {
  const int nk = static_cast<int>(ball_offset_.size()) - 1;
  std::vector<Vec3> mean(nk);
  for (int key = 0; key < nk; ++key) {
    Vec3 s;
    for (int q = ball_offset_[key]; q < ball_offset_[key + 1]; ++q) s += dense[ball_vertex_[q]];
    mean[key] = s / static_cast<double>(ball_offset_[key + 1] - ball_offset_[key]);
  }
  std::vector<Vec3> out(keys_.size());
  for (size_t e = 0; e < keys_.size(); ++e) out[e] = mean[keys_[e][0]] - midpoint(mean[keys_[e][1]], mean[keys_[e][2]]);
  return out;
}

}  // namespace hwm
