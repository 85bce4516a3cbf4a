#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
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

TEST(Msdm, RefusesMeshesWithDifferentConnectivity) {
  const Mesh a = sphere(0);
  EXPECT_THROW(msdm(a, sphere(1)), ParameterError);
}

}  // namespace
}  // namespace hwm
