#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "attacks/attacks.h"
#include "core/error.h"
#include "core/mesh_stats.h"
#include "core/topology.h"
#include "schemes/hierarchical.h"
#include "test_meshes.h"

namespace hwm {
namespace {

const std::string kBunny = "semiregular/wtt_reg_bunny_6_18_66_258_1026_4098_16386.off";

Mesh bunny() {
  Mesh m = read_mesh(test::shared(kBunny));
  normalize_to_unit_sphere(m);
  return m;
}

// Mean magnitude of the cotangent Laplacian over the Voronoi-ish (one third) area: |H| per vertex.
double mean_curvature_magnitude(const Mesh& m) {
  std::vector<Vec3> lap(m.points.size());
  std::vector<double> area(m.points.size(), 0);
  for (const Tri& t : m.faces) {
    for (int i = 0; i < 3; ++i) {
      const int a = t[i], b = t[(i + 1) % 3], c = t[(i + 2) % 3];
      const Vec3 u = m.points[a] - m.points[c], v = m.points[b] - m.points[c];
      const double cot = dot(u, v) / std::max(norm(cross(u, v)), 1e-300);
      lap[a] += (m.points[b] - m.points[a]) * (0.5 * cot);
      lap[b] += (m.points[a] - m.points[b]) * (0.5 * cot);
    }
    const double ar = 0.5 * norm(cross(m.points[t[1]] - m.points[t[0]], m.points[t[2]] - m.points[t[0]]));
    for (int v : t) area[v] += ar / 3;
  }
  double s = 0;
  for (size_t i = 0; i < lap.size(); ++i) s += norm(lap[i]) / (2 * area[i]);
  return s / static_cast<double>(lap.size());
}

TEST(Attacks, SameSeedSameBytesOtherSeedOtherBytes) {
  const Mesh m = bunny();
  AttackOptions a;
  a.noise = 0.0025;
  a.reorder = true;
  a.similarity = true;
  a.smooth = 3;
  a.seed = 7;
  const std::string x = format_mesh(apply_attacks(m, a).mesh, ".off");
  EXPECT_EQ(x, format_mesh(apply_attacks(m, a).mesh, ".off"));
  a.seed = 8;
  EXPECT_NE(x, format_mesh(apply_attacks(m, a).mesh, ".off"));
}

TEST(Attacks, ReorderChangesNoGeometry) {
  const Mesh m = bunny();
  AttackOptions a;
  a.reorder = true;
  a.seed = 3;
  const AttackResult r = apply_attacks(m, a);
  ASSERT_EQ(r.mesh.points.size(), m.points.size());
  int moved = 0;
  for (size_t i = 0; i < r.mesh.points.size(); ++i) {
    EXPECT_EQ(r.mesh.points[i], m.points[r.source[i]]);
    moved += r.source[i] != static_cast<int>(i);
  }
  EXPECT_GT(moved, m.num_vertices() / 2);
  // The same set of oriented triangles, up to the cyclic start.
  auto canon = [](Tri t, const std::vector<int>* src) {
    if (src) for (int& v : t) v = (*src)[v];
    std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
    return t;
  };
  std::set<Tri> before, after;
  for (const Tri& t : m.faces) before.insert(canon(t, nullptr));
  for (const Tri& t : r.mesh.faces) after.insert(canon(t, &r.source));
  EXPECT_EQ(before, after);
}

TEST(Attacks, SimilarityKeepsDistanceRatios) {
  const Mesh m = bunny();
  AttackOptions a;
  a.similarity = true;
  a.seed = 5;
  const Mesh r = apply_attacks(m, a).mesh;
  const double s = norm(r.points[1] - r.points[0]) / norm(m.points[1] - m.points[0]);
  EXPECT_NE(s, 1.0);
  for (int i = 2; i < m.num_vertices(); i += 97)
    EXPECT_NEAR(norm(r.points[i] - r.points[0]) / norm(m.points[i] - m.points[0]), s, 1e-9 * s);
}

// Issue 22: distances after "similarity + reordering" measured the pose (MRMS 604e-3 of the diagonal in
// results.md). The attack knows its transform; undone, each vertex is back where it was.
TEST(Attacks, TheKnownSimilarityIsUndoneForMeasuring) {
  const Mesh m = bunny();
  AttackOptions o;
  o.similarity = true;
  o.reorder = true;
  o.seed = 5;
  const AttackResult r = apply_attacks(m, o);
  ASSERT_TRUE(r.similarity.has_value());
  const Mesh back = aligned_to_input(r);
  double worst = 0, moved = 0;
  for (size_t i = 0; i < back.points.size(); ++i) {
    worst = std::max(worst, norm(back.points[i] - m.points[r.source[i]]));
    moved = std::max(moved, norm(r.mesh.points[i] - m.points[r.source[i]]));
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(moved, 1e-3);  // the attack did move it
  AttackOptions noise;
  noise.noise = 0.001;
  EXPECT_FALSE(apply_attacks(m, noise).similarity.has_value());
}

TEST(Attacks, UniformNoiseStaysWithinAmplitude) {
  const Mesh m = bunny();
  const double d = mean_distance_to_center(m.points);
  for (NoiseKind kind : {NoiseKind::kUniform, NoiseKind::kGaussian}) {
    AttackOptions a;
    a.noise = 0.005;
    a.noise_kind = kind;
    const Mesh r = apply_attacks(m, a).mesh;
    double maxc = 0, sum2 = 0;
    for (size_t i = 0; i < m.points.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const double e = r.points[i][k] - m.points[i][k];
        maxc = std::max(maxc, std::abs(e));
        sum2 += e * e;
      }
    const double rms = std::sqrt(sum2 / (3.0 * m.points.size()));
    if (kind == NoiseKind::kUniform) {
      EXPECT_LE(maxc, 0.005 * d);
      EXPECT_NEAR(rms, 0.005 * d / std::sqrt(3.0), 0.05 * 0.005 * d);  // uniform: sigma = A / sqrt(3)
    } else {
      EXPECT_NEAR(rms, 0.005 * d, 0.05 * 0.005 * d);
      EXPECT_GT(maxc, 3 * 0.005 * d);  // 49k draws: a tail beyond 3 sigma is certain
    }
  }
}

TEST(Attacks, SmoothingLowersMeanCurvatureMagnitude) {
  const Mesh m = bunny();
  double prev = mean_curvature_magnitude(m);
  for (int it : {10, 30, 50}) {
    AttackOptions a;
    a.smooth = it;
    const double h = mean_curvature_magnitude(apply_attacks(m, a).mesh);
    EXPECT_LT(h, prev) << it << " iterations";
    prev = h;
  }
}

TEST(Attacks, SmoothingInverseUndoesSmoothingStepByStep) {
  const Mesh m = bunny();
  AttackOptions a;
  a.smooth = 30;
  Mesh s = apply_attacks(m, a).mesh;
  const SmoothingInverse inverse(s.faces, s.num_vertices(), 0.1);
  std::vector<Vec3> p = s.points;
  double before = 0, after = 0;
  for (size_t i = 0; i < p.size(); ++i) before = std::max(before, norm(p[i] - m.points[i]));
  for (int i = 0; i < 30; ++i) inverse.undo_step(p);
  for (size_t i = 0; i < p.size(); ++i) after = std::max(after, norm(p[i] - m.points[i]));
  EXPECT_GT(before, 1e-3);
  EXPECT_LT(after, 1e-7);
  // One step undone and redone gives the input back.
  std::vector<Vec3> q = s.points;
  inverse.undo_step(q);
  Mesh redo = s;
  redo.points = q;
  laplacian_smooth(redo, 1, 0.1);
  for (size_t i = 0; i < q.size(); ++i) ASSERT_LT(norm(redo.points[i] - s.points[i]), 1e-9);
  EXPECT_THROW(SmoothingInverse(s.faces, s.num_vertices(), 0.5), ParameterError);
  EXPECT_THROW(SmoothingInverse(s.faces, s.num_vertices(), 0), ParameterError);
}

TEST(Attacks, CenterQuantizationLeavesAtMostTwoToTheBDistances) {
  const Mesh m = bunny();
  Vec3 c;
  for (const Vec3& p : m.points) c += p;
  c = c / static_cast<double>(m.points.size());
  for (int bits : {7, 8, 9}) {
    AttackOptions a;
    a.quantize = bits;
    const Mesh r = apply_attacks(m, a).mesh;
    std::vector<double> d;
    for (const Vec3& p : r.points) d.push_back(norm(p - c));
    std::sort(d.begin(), d.end());
    int distinct = 1;
    for (size_t i = 1; i < d.size(); ++i) distinct += d[i] - d[i - 1] > 1e-12;
    EXPECT_LE(distinct, 1 << bits);
    EXPECT_GT(distinct, (1 << bits) / 4);
  }
}

TEST(Attacks, BBoxQuantizationLeavesAtMostTwoToTheBValuesPerAxis) {
  const Mesh m = bunny();
  AttackOptions a;
  a.quantize = 8;
  a.quantize_mode = QuantizeMode::kBBox;
  const Mesh r = apply_attacks(m, a).mesh;
  for (int k = 0; k < 3; ++k) {
    std::set<double> values;
    for (const Vec3& p : r.points) values.insert(p[k]);
    EXPECT_LE(values.size(), 256u);
    EXPECT_GT(values.size(), 64u);
  }
}

TEST(Attacks, LocalAttacksLeaveEveryVertexOutsideTheRegionUntouched) {
  const Mesh m = bunny();
  for (int kind = 0; kind < 3; ++kind) {
    AttackOptions a;
    a.region.center = 1234;
    a.region.radius = 0.25;
    if (kind == 0) a.local_noise = 0.005;
    if (kind == 1) a.local_pull = 0.05;
    if (kind == 2) a.local_rotate = 15;
    const AttackResult r = apply_attacks(m, a);
    const std::vector<std::uint8_t> mask = region_mask(m, a.region);
    int inside = 0, moved = 0;
    for (size_t i = 0; i < m.points.size(); ++i) {
      EXPECT_EQ(r.region[i], mask[i]);
      if (!mask[i]) {
        ASSERT_EQ(r.mesh.points[i], m.points[i]) << "kind " << kind << " vertex " << i;
      } else {
        ++inside;
        moved += !(r.mesh.points[i] == m.points[i]);
      }
    }
    EXPECT_GT(inside, 100);
    EXPECT_GT(moved, inside / 2) << "kind " << kind;
  }
}

TEST(Attacks, LocalAttackWithoutRegionIsAnError) {
  AttackOptions a;
  a.local_pull = 0.1;
  EXPECT_THROW(apply_attacks(bunny(), a), ParameterError);
  a.region.center = 1 << 30;
  a.region.radius = 0.1;
  EXPECT_THROW(apply_attacks(bunny(), a), ParameterError);
}

TEST(Attacks, PrecisionRoundsEveryCoordinate) {
  const Mesh m = bunny();
  AttackOptions a;
  a.precision = 6;
  const Mesh r = apply_attacks(m, a).mesh;
  for (size_t i = 0; i < m.points.size(); ++i) EXPECT_EQ(r.points[i], round_to_digits(m.points[i], 6));
}

TEST(Attacks, ConnectivityAttacksLoseTheStructureWithoutCrashing) {
  const Mesh m = bunny();
  for (int kind = 0; kind < 4; ++kind) {
    AttackOptions a;
    if (kind == 0) a.crop = 0.2;
    if (kind == 1) a.simplify = 0.5;
    if (kind == 2) a.subdivide = "loop";
    if (kind == 3) a.subdivide = "midpoint";
    const AttackResult r = apply_attacks(m, a);
    EXPECT_TRUE(r.connectivity_changed);
    validate_mesh(r.mesh, "attacked");
    const Hierarchy h = analyze(r.mesh);
    if (kind < 2) {
      EXPECT_EQ(h.num_levels(), 0) << h.stop_reason;
    } else {
      EXPECT_EQ(h.num_levels(), 7);  // one level more: the marks are then read at the wrong levels
    }
    if (kind == 1) {
      EXPECT_NEAR(r.mesh.num_vertices(), m.num_vertices() / 2, 2);
    }
  }
}

}  // namespace
}  // namespace hwm
