#include <gtest/gtest.h>

#include <numbers>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <fstream>

#include "attacks/attacks.h"
#include "attacks/subdivision.h"
#include "core/error.h"
#include "core/mesh_stats.h"
#include "keys/keys.h"
#include "metrics/closest_point.h"
#include "metrics/hausdorff.h"
#include "metrics/msdm.h"
#include "test_meshes.h"

namespace hwm {
namespace {

Mesh sphere(int subdivisions) {
  Mesh m = subdivide(read_mesh(test::shared("semiregular/fixtures/wtt_ico_12_42_162_642.off")), SubdivisionScheme::kMidpoint,
                     subdivisions);
  Vec3 c = bounding_box(m.points).center();
  for (Vec3& p : m.points) p = normalized(p - c);
  return m;
}

TEST(ClosestPoint, MatchesBruteForce) {
  const Mesh m = sphere(0);
  const TriangleBvh bvh(m);
  KeyedStream s(seed_key(11));
  for (int i = 0; i < 500; ++i) {
    const Vec3 p{s.uniform(-1.5, 1.5), s.uniform(-1.5, 1.5), s.uniform(-1.5, 1.5)};
    double best = INFINITY;
    for (const Tri& t : m.faces)
      best = std::min(best, norm2(closest_on_triangle(p, m.points[t[0]], m.points[t[1]], m.points[t[2]]) - p));
    const ClosestHit h = bvh.closest(p);
    EXPECT_EQ(h.distance2, best);
    // A bound above the answer changes nothing; one below it is recovered from.
    EXPECT_EQ(bvh.closest(p, best * 1.5 + 1e-12).distance2, best);
    EXPECT_EQ(bvh.closest(p, best * 0.5).distance2, best);
  }
}

// The grid answers exactly as the hierarchy does (same distance, face and point, bit for bit), whatever
// the hint: the previous answer, a random face or the true face; near the surface and far from it; on
// a curved mesh with noise, on a flat one, and with degenerate triangles.
TEST(ClosestPoint, GridAnswersAsTheHierarchyWhateverTheHint) {
  Mesh noisy = sphere(2);
  AttackOptions ao;
  ao.noise = 0.01;
  noisy = apply_attacks(noisy, ao).mesh;
  Mesh flat;  // a 30 x 30 grid in z = 0
  for (int y = 0; y <= 30; ++y)
    for (int x = 0; x <= 30; ++x) flat.points.push_back({x / 30.0, y / 30.0, 0});
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 30; ++x) {
      const int v = y * 31 + x;
      flat.faces.push_back({v, v + 1, v + 32});
      flat.faces.push_back({v, v + 32, v + 31});
    }
  Mesh degenerate = noisy;
  degenerate.points.push_back(degenerate.points[0]);
  degenerate.points.push_back(degenerate.points[1]);
  const int n = degenerate.num_vertices();
  degenerate.faces.push_back({n - 2, n - 1, n - 1});  // a segment
  degenerate.faces.push_back({0, n - 2, 0});          // a point
  for (const Mesh* m : {&noisy, &flat, &degenerate}) {
    const TriangleBvh plain(*m);
    const TriangleBvh grid(*m, SpatialIndex::kGrid);
    ASSERT_TRUE(grid.has_grid());
    KeyedStream s(seed_key(12));
    int prev = -1;
    for (int i = 0; i < 4000; ++i) {
      const double spread = i % 4 == 3 ? 2.0 : 0.05;  // mostly near the surface, sometimes far
      const Vec3& base = m->points[s.below(static_cast<uint64_t>(m->num_vertices()))];
      const Vec3 p = base + Vec3{s.uniform(-spread, spread), s.uniform(-spread, spread), s.uniform(-spread, spread)};
      const ClosestHit want = plain.closest(p);
      for (int hint : {prev, static_cast<int>(s.below(static_cast<uint64_t>(m->num_faces()))), want.face, -1}) {
        const ClosestHit got = grid.closest_from(p, hint);
        ASSERT_EQ(got.distance2, want.distance2);
        ASSERT_EQ(got.face, want.face);
        ASSERT_EQ(got.point.x, want.point.x);
        ASSERT_EQ(got.point.y, want.point.y);
        ASSERT_EQ(got.point.z, want.point.z);
      }
      prev = want.face;
      if (i % 16 == 0) {  // the queries the grid hands to the hierarchy
        const ClosestHit c = grid.closest(p);
        ASSERT_EQ(c.distance2, want.distance2);
        ASSERT_EQ(c.face, want.face);
        const Vec3 normal = p - base;
        const ClosestHit fw = plain.closest_facing(p, normal), fg = grid.closest_facing(p, normal);
        ASSERT_EQ(fg.distance2, fw.distance2);
        ASSERT_EQ(fg.face, fw.face);
      }
    }
  }
}

// A CAD cap (a fan of long slivers meeting at its hub, as OpenSCAD writes a cylinder's end) crowds the cells
// round the hub: there the grid would read every triangle for each query (a remesh of such a part spent
// minutes in it), so the index keeps the hierarchy alone, with the same answers.
TEST(ClosestPoint, ACrowdedFanGetsTheHierarchyAlone) {
  Mesh fan;
  fan.points.push_back({0, 0, 0});
  const int n = 200;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * std::numbers::pi * k / n;
    fan.points.push_back({std::cos(a), std::sin(a), 0});
  }
  for (int k = 0; k < n; ++k) fan.faces.push_back({0, 1 + k, 1 + (k + 1) % n});
  const TriangleBvh plain(fan), grid(fan, SpatialIndex::kGrid);
  EXPECT_FALSE(grid.has_grid());
  KeyedStream s(seed_key(13));
  for (int i = 0; i < 500; ++i) {
    const Vec3 p{s.uniform(-0.05, 0.05), s.uniform(-0.05, 0.05), s.uniform(-0.01, 0.01)};
    const ClosestHit got = grid.closest_from(p, static_cast<int>(s.below(n))), want = plain.closest(p);
    ASSERT_EQ(got.distance2, want.distance2);
    ASSERT_EQ(got.face, want.face);
  }
}

// Queries near the surface are answered by the grid alone, without a hint; the hierarchy is built on the
// first query that needs it, and the faces are stored in a coherent order.
TEST(ClosestPoint, GridBuildsTheHierarchyOnlyWhenAQueryNeedsIt) {
  const Mesh m = sphere(3);
  const TriangleBvh plain(m), grid(m, SpatialIndex::kGrid);
  ASSERT_TRUE(grid.has_grid());
  EXPECT_FALSE(grid.hierarchy_built());
  std::vector<int> seen(m.num_faces(), 0);
  for (int f : grid.faces_in_order()) ++seen[f];
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), m.num_faces());
  double step = 0, mean_edge = 0;
  for (int i = 0; i < m.num_faces(); ++i) {
    const Tri& t = m.faces[grid.faces_in_order()[i]];
    mean_edge += norm(m.points[t[1]] - m.points[t[0]]) / m.num_faces();
    if (i > 0) step += norm(m.points[t[0]] - m.points[m.faces[grid.faces_in_order()[i - 1]][0]]) / (m.num_faces() - 1);
  }
  EXPECT_LT(step, 3 * mean_edge);
  for (int v = 0; v < m.num_vertices(); ++v) {
    const Vec3 p = m.points[v] * 1.001;
    const ClosestHit got = grid.closest_from(p, -1), want = plain.closest(p);
    ASSERT_EQ(got.distance2, want.distance2);
    ASSERT_EQ(got.face, want.face);
  }
  EXPECT_FALSE(grid.hierarchy_built());
  EXPECT_EQ(grid.closest_from({0, 0, 0}, 0).distance2, plain.closest({0, 0, 0}).distance2);  // far: 27+ cells
  EXPECT_TRUE(grid.hierarchy_built());
}

// Metro's distances are measured face by face without storing the samples; the sample set is the one
// surface_samples lists, so the count, the maximum and the mean agree with measuring that list.
TEST(Hausdorff, StreamedMetroSamplesMatchTheListedSamples) {
  const Mesh a = read_mesh(test::shared("reference/elephant.off"));
  const Mesh b = read_mesh(test::shared("reference/elephant_noise0.0025.off"));
  DistanceOptions o;
  o.vertex_fields = true;
  const MeshDistance d = mesh_distance(a, b, o);
  const std::vector<Vec3> samples = surface_samples(a, SamplingMode::kMetro, 10LL * std::max(a.num_faces(), b.num_faces()));
  const std::vector<double> dist = distances_to_surface(samples, TriangleBvh(b));
  EXPECT_EQ(d.ab.samples, static_cast<long long>(samples.size()));
  double mx = 0, sum = 0;
  for (double x : dist) mx = std::max(mx, x), sum += x;
  EXPECT_EQ(d.ab.max, mx);
  EXPECT_NEAR(d.ab.mean, sum / static_cast<double>(dist.size()), 1e-12 * d.ab.mean);
  ASSERT_EQ(d.field_a.size(), static_cast<size_t>(a.num_vertices()));
  for (int v = 0; v < a.num_vertices(); ++v) ASSERT_EQ(d.field_a[v], dist[v]);  // the vertices come first
}

TEST(Hausdorff, ExactOnASphereScaledByOnePercent) {
  const Mesh a = sphere(1);
  Mesh b = a;
  for (Vec3& p : b.points) p = p * 1.01;
  for (SamplingMode mode : {SamplingMode::kMetro, SamplingMode::kArea}) {
    DistanceOptions o;
    o.sampling = mode;
    o.samples = 200000;
    const MeshDistance d = mesh_distance(a, b, o);
    if (mode == SamplingMode::kMetro) {  // B's vertices are samples: the farthest points, exactly 0.01 away
      EXPECT_NEAR(d.hd, 0.01, 1e-12);
    } else {
      EXPECT_LE(d.hd, 0.01 + 1e-12);
      EXPECT_GT(d.hd, 0.0099);
    }
    EXPECT_LE(d.ab.max, 0.01 + 1e-12);
    EXPECT_GT(d.ab.rms, 0.0099);
  }
}

TEST(Hausdorff, IdenticalMeshesAreAtDistanceZero) {
  const Mesh a = sphere(1);
  const MeshDistance d = mesh_distance(a, a);
  EXPECT_LT(d.hd, 1e-15);  // edge samples are interpolated, so they sit within rounding of the surface
  EXPECT_LT(d.mrms, 1e-15);
}

TEST(Hausdorff, ResultsDoNotDependOnTheThreadCount) {
  const Mesh a = read_mesh(test::shared("reference/elephant.off"));
  const Mesh b = read_mesh(test::shared("reference/elephant_noise0.0025.off"));
  DistanceOptions o1, o2;
  o1.threads = 1;
  o2.threads = 4;
  const MeshDistance d1 = mesh_distance(a, b, o1), d2 = mesh_distance(a, b, o2);
  EXPECT_EQ(d1.hd, d2.hd);
  EXPECT_EQ(d1.mrms, d2.mrms);
  EXPECT_EQ(d1.ab.mean, d2.ab.mean);
  EXPECT_EQ(d1.field_a, d2.field_a);
}

TEST(Hausdorff, AreaSamplingRmsConvergesToDense) {
  const Mesh a = read_mesh(test::shared("reference/dragon.off"));
  const Mesh b = read_mesh(test::shared("reference/dragon_smooth10.off"));
  DistanceOptions lo, hi;
  lo.sampling = hi.sampling = SamplingMode::kArea;
  lo.samples = 300000;
  hi.samples = 3000000;
  lo.vertex_fields = hi.vertex_fields = false;
  const MeshDistance dl = mesh_distance(a, b, lo), dh = mesh_distance(a, b, hi);
  EXPECT_NEAR(dl.ab.rms / dh.ab.rms, 1.0, 0.01);
  EXPECT_NEAR(dl.ba.rms / dh.ba.rms, 1.0, 0.01);
}

// Metro 4.07's default run on the pairs of ../shared/meshes/reference: HD within 1%, MRMS within 3%.
TEST(Hausdorff, MatchesMetroOnTheReferencePairs) {
  std::ifstream f(test::shared("reference/reference_values.json"));
  const nlohmann::json ref = nlohmann::json::parse(f);
  int pairs = 0;
  for (const auto& [name, values] : ref.items()) {
    const size_t vs = name.find(" vs ");
    const Mesh a = read_mesh(test::shared("reference/" + name.substr(0, vs)));
    const Mesh b = read_mesh(test::shared("reference/" + name.substr(vs + 4)));
    DistanceOptions o;
    o.vertex_fields = false;
    const MeshDistance d = mesh_distance(a, b, o);
    const auto& m = values["metro_default"];
    EXPECT_NEAR(d.hd / m["hd"].get<double>(), 1.0, 0.01) << name;
    EXPECT_NEAR(d.mrms / m["mrms"].get<double>(), 1.0, 0.03) << name;
    ++pairs;
  }
  EXPECT_EQ(pairs, 8);
}

TEST(Hausdorff, DistanceGrowsWithNoise) {
  const Mesh a = read_mesh(test::shared("reference/elephant.off"));
  double prev = 0;
  for (double amp : {0.0005, 0.0025, 0.005}) {
    AttackOptions o;
    o.noise = amp;
    const MeshDistance d = mesh_distance(a, apply_attacks(a, o).mesh);
    EXPECT_GT(d.mrms, prev);
    prev = d.mrms;
  }
}

TEST(Msdm, ZeroForIdenticalInUnitRangeAndGrowingWithNoiseOnEverySharedSemiregularMesh) {
  for (const test::MeshCase& c : test::semiregular_cases()) {
    Mesh a = read_mesh(test::shared(c.file));
    normalize_to_unit_sphere(a);
    EXPECT_EQ(msdm(a, a).msdm, 0.0) << c.file;
    double prev = 0;
    for (double amp : {0.0005, 0.0025, 0.005}) {
      AttackOptions o;
      o.noise = amp;
      const double m = msdm(a, apply_attacks(a, o).mesh).msdm;
      EXPECT_GT(m, prev) << c.file << " noise " << amp;
      EXPECT_LE(m, 1.0) << c.file;
      prev = m;
    }
  }
}

// The normal-cycle curvature is a curvature (1 / length): on a sphere of radius R it is c / R whatever R,
// c a little below 1 because MEPP's walk skips the edges that cross the ball sideways (measured 0.78).
TEST(Msdm, NormalCycleCurvatureScalesAsTheInverseRadiusOnASphere) {
  std::vector<double> c;
  for (double radius : {0.5, 2.0}) {
    Mesh m = sphere(2);
    for (Vec3& p : m.points) p = p * radius;
    const std::vector<double> k = normal_cycle_curvature(m, 0.1 * radius);
    double mean = 0;
    for (double x : k) mean += x / k.size();
    c.push_back(mean * radius);
  }
  EXPECT_NEAR(c[0], c[1], 1e-9);
  EXPECT_GT(c[0], 0.7);
  EXPECT_LT(c[0], 1.0);
}

// Against MEPP's MSDM component on the reference pairs (docs/metrics.md): MEPP's walk (a stack, the
// circulation order of a CGAL Polyhedron built from the file), one window per mesh, the covariance's windowed
// pairing and the asin dihedral angle give every pair within 3e-5 of MEPP (pinned at 0.5%; before, with one
// window read at A's positions and atan2, 0.80 to 1.07).
TEST(Msdm, EqualsMeppOnTheReferencePairs) {
  std::ifstream f(test::shared("reference/reference_values.json"));
  const nlohmann::json ref = nlohmann::json::parse(f);
  for (const auto& [name, values] : ref.items()) {
    const size_t vs = name.find(" vs ");
    const Mesh a = read_mesh(test::shared("reference/" + name.substr(0, vs)));
    const Mesh b = read_mesh(test::shared("reference/" + name.substr(vs + 4)));
    const double ratio = msdm(a, b).msdm / values["msdm_mepp"].get<double>();
    EXPECT_NEAR(ratio, 1.0, 0.005) << name;
    EXPECT_NEAR(ratio, 1.0, 1e-4) << name << " (measured within 3e-5)";
  }
}

// MEPP's value depends on the file's face order (the walk's circulation starts at each vertex's last face):
// the same pair with its faces listed in another order gives a slightly different MSDM, and the same order
// gives the same value bit for bit.
TEST(Msdm, DependsOnTheFaceOrderAsMeppDoes) {
  const Mesh a = read_mesh(test::shared("reference/elephant.off"));
  const Mesh b = read_mesh(test::shared("reference/elephant_smooth10.off"));
  const double base = msdm(a, b).msdm;
  EXPECT_EQ(msdm(a, b).msdm, base);
  Mesh ra = a, rb = b;
  std::reverse(ra.faces.begin(), ra.faces.end());
  std::reverse(rb.faces.begin(), rb.faces.end());
  const double reordered = msdm(ra, rb).msdm;
  EXPECT_NE(reordered, base);
  EXPECT_NEAR(reordered / base, 1.0, 0.05);
}

// Open meshes: the walks stop at the boundary (they only follow edges that exist), and every local value
// stays finite; boundary vertices circulate through the border as a CGAL Polyhedron does.
TEST(Msdm, OpenMeshesWalkToTheBoundary) {
  Mesh a = read_mesh(test::shared("semiregular/fixtures/wtt_hat_13_37_121.off"));
  normalize_to_unit_sphere(a);
  AttackOptions o;
  o.noise = 0.002;
  const Mesh b = apply_attacks(a, o).mesh;
  const MsdmResult r = msdm(a, b);
  EXPECT_GT(r.msdm, 0.0);
  EXPECT_LE(r.msdm, 1.0);
  for (double l : r.local) EXPECT_TRUE(std::isfinite(l));
  const Msdm2Result r2 = msdm2(a, b);
  EXPECT_GT(r2.msdm2, 0.0);
  EXPECT_TRUE(std::isfinite(r2.msdm2));
}

TEST(Msdm2, ZeroForIdenticalInUnitRangeAndGrowingWithNoise) {
  for (const std::string name : {"elephant", "dragon"}) {
    const Mesh a = read_mesh(test::shared("reference/" + name + ".off"));
    const Msdm2Result same = msdm2(a, a);
    EXPECT_EQ(same.msdm2, 0.0) << name;
    double prev = 0;
    for (const std::string amp : {"0.0005", "0.0025", "0.005"}) {
      const Msdm2Result r = msdm2(a, read_mesh(test::shared("reference/" + name + "_noise" + amp + ".off")));
      EXPECT_GT(r.msdm2, prev) << name << " noise " << amp;
      EXPECT_LE(r.original_to_degraded, 1.0);
      EXPECT_LE(r.degraded_to_original, 1.0);
      EXPECT_DOUBLE_EQ(r.msdm2, (r.original_to_degraded + r.degraded_to_original) / 2);
      EXPECT_EQ(r.local_degraded.size(), a.points.size());
      prev = r.msdm2;
    }
  }
}

// MSDM2 needs no shared connectivity: a Loop-subdivided copy (same surface, other vertices) is far closer
// to the original than a noisy copy with the original's connectivity.
TEST(Msdm2, ComparesMeshesWithDifferentConnectivity) {
  const Mesh a = read_mesh(test::shared("reference/elephant.off"));
  const Mesh fine = subdivide(a, SubdivisionScheme::kMidpoint, 1);
  const Msdm2Result r = msdm2(a, fine);
  EXPECT_EQ(r.local_degraded.size(), fine.points.size());
  EXPECT_EQ(r.local_original.size(), a.points.size());
  const double noisy = msdm2(a, read_mesh(test::shared("reference/elephant_noise0.0025.off"))).msdm2;
  EXPECT_LT(r.msdm2, noisy);
}

// Against MEPP2's filter on the reference pairs (docs/metrics.md): the side of the windowed mesh, double
// coordinates, Heron-weighted matched curvatures, matched positions and weights and the asin dihedral angle
// give both directions of every pair within 0.2% of MEPP2 (pinned at 0.5%).
TEST(Msdm2, EqualsMepp2OnTheReferencePairs) {
  std::ifstream f(test::shared("reference/reference_values.json"));
  const nlohmann::json ref = nlohmann::json::parse(f);
  for (const auto& [name, values] : ref.items()) {
    const size_t vs = name.find(" vs ");
    const Mesh a = read_mesh(test::shared("reference/" + name.substr(0, vs)));
    const Mesh b = read_mesh(test::shared("reference/" + name.substr(vs + 4)));
    const Msdm2Result r = msdm2(a, b);
    const double m_od = values["msdm2_mepp2_original_to_degraded"].get<double>();
    const double m_do = values["msdm2_mepp2_degraded_to_original"].get<double>();
    EXPECT_NEAR(r.original_to_degraded / m_od, 1.0, 0.005) << name;
    EXPECT_NEAR(r.degraded_to_original / m_do, 1.0, 0.005) << name;
    EXPECT_NEAR(r.msdm2 / ((m_od + m_do) / 2), 1.0, 0.005) << name;
  }
}

// The 2006 cube combination, still selectable, gives larger local values than the linear one (a power mean
// of exponent 3 is at least the arithmetic mean), so MSDM2 with it is larger on a noisy pair.
TEST(Msdm2, CubeCombinationIsAtLeastTheLinearOne) {
  const Mesh a = read_mesh(test::shared("reference/elephant.off"));
  const Mesh b = read_mesh(test::shared("reference/elephant_noise0.0025.off"));
  Msdm2Options cube;
  cube.combination_exponent = 3;
  const Msdm2Result lin = msdm2(a, b), cub = msdm2(a, b, cube);
  EXPECT_GT(cub.original_to_degraded, lin.original_to_degraded * 1.1);
  EXPECT_GT(cub.degraded_to_original, lin.degraded_to_original * 1.1);
}

TEST(Msdm, RefusesMeshesWithDifferentConnectivity) {
  const Mesh a = sphere(0);
  EXPECT_THROW(msdm(a, sphere(1)), ParameterError);
}

}  // namespace
}  // namespace hwm
