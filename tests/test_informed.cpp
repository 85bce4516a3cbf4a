// Informed extraction (issue 18, docs/informed.md) with the project's own connectivity attacks: the robust mark
// read through decimation, subdivision and cropping, after a similarity, reordering and a 7-digit file; a
// suspect of another shape is refused; wrong keys and the unwatermarked original never read an intact payload.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "attacks/attacks.h"
#include "core/mesh_stats.h"
#include "informed/informed.h"
#include "io/mesh_io.h"
#include "schemes/hierarchical.h"
#include "test_meshes.h"

namespace hwm {
namespace {

const Bits kPayload = bits_from_hex("5eed0123456789ab");

struct Marked {
  Mesh original, watermarked;
  WatermarkParams params;
  Keys keys = Keys::from_passphrase("informed key");
};

// The regular bunny at J = 4 (16386 vertices, 768 coarsest edges, the smoothed primitive and the code).
const Marked& bunny() {
  static const Marked m = [] {
    Marked r;
    r.original = read_mesh(test::shared("semiregular/wtt_reg_bunny_6_18_66_258_1026_4098_16386.off"));
    normalize_to_unit_sphere(r.original);
    r.params.max_levels = 4;
    Hierarchy h = analyze(r.original, analysis_options(r.params));
    EmbedRequest req;
    req.robust = kPayload;
    embed_watermarks(h, req, r.keys, r.params);
    r.watermarked = r.original;
    r.watermarked.points = h.levels[0].points;
    return r;
  }();
  return m;
}

// The attack, then reordering and a random similarity, through a file at 7 significant digits.
Mesh received(const Mesh& m, AttackOptions o, std::uint64_t seed) {
  o.seed = seed;
  Mesh attacked = apply_attacks(m, o).mesh;
  AttackOptions pose;
  pose.seed = seed + 1000;
  pose.reorder = true;
  pose.similarity = true;
  pose.precision = 7;
  return apply_attacks(attacked, pose).mesh;
}

InformedExtraction informed(const Mesh& suspect, const Mesh& reference, const Marked& m, const Keys& keys) {
  const Hierarchy h = analyze(reference, analysis_options(m.params));
  return extract_informed(suspect, reference, h, keys, m.params, 64, kPayload);
}

void expect_intact(const InformedExtraction& x, const std::string& what) {
  ASSERT_TRUE(x.matched) << what << ": " << x.mismatch;
  ASSERT_TRUE(x.robust) << what << ": " << x.robust_error;
  EXPECT_TRUE(x.robust->intact) << what;
  EXPECT_GE(x.robust->correlation.value_or(0), 0.95) << what;
  EXPECT_LT(x.registration.rms_residual, 0.005) << what;
}

struct Case {
  const char* name;
  AttackOptions attack;
};

std::vector<Case> cases() {
  std::vector<Case> c;
  auto add = [&](const char* n, auto f) {
    AttackOptions o;
    f(o);
    c.push_back({n, o});
  };
  add("nothing", [](AttackOptions&) {});
  add("simplify_half", [](AttackOptions& o) { o.simplify = 0.5; });
  add("simplify_tenth", [](AttackOptions& o) { o.simplify = 0.1; });
  add("loop", [](AttackOptions& o) { o.subdivide = "loop"; });
  add("midpoint", [](AttackOptions& o) { o.subdivide = "midpoint"; });
  add("crop_30", [](AttackOptions& o) { o.crop = 0.3; });
  add("crop_half", [](AttackOptions& o) { o.crop = 0.5; });
  add("chain", [](AttackOptions& o) {  // decimation 50% + 0.1% noise + crop to 70%
    o.simplify = 0.5;
    o.noise = 0.001;
    o.crop = 0.3;
  });
  return c;
}

class InformedAttack : public testing::TestWithParam<Case> {};

TEST_P(InformedAttack, ReadsTheMarkWithEitherReference) {
  const Marked& m = bunny();
  const Mesh suspect = received(m.watermarked, GetParam().attack, 7);
  const InformedExtraction with_marked = informed(suspect, m.watermarked, m, m.keys);
  expect_intact(with_marked, std::string(GetParam().name) + " (watermarked reference)");
  const InformedExtraction with_original = informed(suspect, m.original, m, m.keys);
  expect_intact(with_original, std::string(GetParam().name) + " (original reference)");
  // The similarity is recovered: the registration's scale undoes the random one (to 0.1%).
  EXPECT_GT(with_marked.registration.overlap, 0.95) << GetParam().name;
  if (GetParam().attack.crop > 0) EXPECT_GT(with_marked.robust->erased_edges, 0) << GetParam().name;
  else EXPECT_EQ(with_marked.resampling.erased_count, 0) << GetParam().name;
}

INSTANTIATE_TEST_SUITE_P(Bunny, InformedAttack, testing::ValuesIn(cases()),
                         [](const auto& i) { return std::string(i.param.name); });

TEST(Informed, AnotherShapeIsRefusedWithTheResidual) {
  const Marked& m = bunny();
  Mesh other = read_mesh(test::shared("semiregular/neuralsubdiv_cartoon_elephant_001_subd2.obj"));
  other = received(other, {}, 3);
  const InformedExtraction x = informed(other, m.watermarked, m, m.keys);
  EXPECT_FALSE(x.matched);
  EXPECT_FALSE(x.robust);
  EXPECT_NE(x.mismatch.find("the suspect does not match the reference"), std::string::npos) << x.mismatch;
  EXPECT_NE(x.mismatch.find("of the diagonal after alignment"), std::string::npos) << x.mismatch;
}

TEST(Informed, TheUnwatermarkedOriginalNeverReadsThePayload) {
  // The original against its own watermarked copy: what the resampling keeps of the reference (its
  // vertices' tangential positions) must not carry the mark.
  const Marked& m = bunny();
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    AttackOptions o;
    if (seed == 2) o.simplify = 0.5;
    if (seed == 3) o.subdivide = "loop";
    const InformedExtraction x = informed(received(m.original, o, seed), m.watermarked, m, m.keys);
    ASSERT_TRUE(x.matched) << x.mismatch;
    ASSERT_TRUE(x.robust);
    EXPECT_FALSE(x.robust->intact) << "seed " << seed;
    EXPECT_LT(std::abs(x.robust->correlation.value_or(0)), 0.5) << "seed " << seed;
  }
}

TEST(Informed, AWrongKeyNeverReportsAnIntactPayloadOver1000Tries) {
  const Marked& m = bunny();
  AttackOptions o;
  o.simplify = 0.5;
  const Mesh suspect = received(m.watermarked, o, 11);
  const Hierarchy h = analyze(m.watermarked, analysis_options(m.params));
  const InformedExtraction x = extract_informed(suspect, m.watermarked, h, m.keys, m.params, 64, kPayload);
  ASSERT_TRUE(x.matched);
  // One geometry per try (the smoothing hypotheses, 50 more per try, are left to the blind suite's smoothed copy).
  RobustOptions ro = m.params.robust;
  ro.unsmooth = 0;
  int intact = 0;
  double sum = 0;
  for (int i = 0; i < 1000; ++i) {
    const Keys wrong = Keys::from_passphrase("wrong informed key " + std::to_string(i));
    const RobustExtraction r = extract_robust_informed(h, x.resampling.points, x.resampling.erased, 64, wrong, ro, kPayload);
    intact += r.intact;
    sum += r.correlation.value_or(0);
    EXPECT_EQ(r.hypotheses, 1);
  }
  EXPECT_EQ(intact, 0);
  EXPECT_LT(std::abs(sum / 1000), 0.05);  // centred on 0 (the standard error is 0.004)
  EXPECT_TRUE(extract_robust_informed(h, x.resampling.points, x.resampling.erased, 64, m.keys, ro, kPayload).intact);
}

TEST(Informed, ErasuresCountTheEdgesWhosePrimitiveReadsAnErasedVertex) {
  const Marked& m = bunny();
  const Hierarchy h = analyze(m.watermarked, analysis_options(m.params));
  std::vector<std::uint8_t> none(m.watermarked.points.size(), 0), all(m.watermarked.points.size(), 1);
  const RobustExtraction clean = extract_robust_informed(h, m.watermarked.points, none, 64, m.keys, m.params.robust, kPayload);
  EXPECT_TRUE(clean.intact);
  EXPECT_EQ(clean.erased_edges, 0);
  EXPECT_EQ(clean.correlation.value_or(0), 1.0);
  const RobustExtraction gone = extract_robust_informed(h, m.watermarked.points, all, 64, m.keys, m.params.robust, kPayload);
  EXPECT_FALSE(gone.intact);
  EXPECT_EQ(gone.erased_edges, gone.edges_used);
  // Erasing the dense vertex of one end of coarsest edge 0 erases that edge and the few around that end.
  const int J = h.num_levels();
  int dense = h.details[J].edges[0][0];
  for (int k = J; k >= 1; --k) dense = h.details[k].even[dense];
  std::vector<std::uint8_t> one = none;
  one[dense] = 1;
  const RobustPlan plan = plan_robust(h, 64, m.keys, m.params.robust);
  const std::vector<std::uint8_t> touched = edges_touching(h, one, plan.smooth.get());
  const int n = static_cast<int>(std::count(touched.begin(), touched.end(), 1));
  EXPECT_EQ(touched[0], 1);
  EXPECT_GE(n, 3);
  EXPECT_LE(n, 30);
  const RobustExtraction some = extract_robust_informed(h, m.watermarked.points, one, 64, m.keys, m.params.robust, kPayload);
  EXPECT_TRUE(some.intact);
  EXPECT_GT(some.erased_edges, 0);
  EXPECT_LE(some.erased_edges, n);
}

}  // namespace
}  // namespace hwm
