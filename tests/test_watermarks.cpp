#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <set>

#include "core/error.h"
#include "core/mesh_stats.h"
#include "attacks/subdivision.h"
#include "core/topology.h"
#include "schemes/hierarchical.h"
#include "schemes/scalar_costa.h"
#include "test_meshes.h"

namespace hwm {
namespace {

struct Case {
  std::string file;
  int max_levels;
};

const Bits kRobust = bits_from_hex("c0ffee0123456789");
const std::string kText = "hierarchical watermarking: the high-capacity payload";

Mesh load_normalized(const std::string& rel) {
  Mesh m = read_mesh(test::shared(rel));
  normalize_to_unit_sphere(m);
  return m;
}

struct Marked {
  Mesh mesh;
  EmbedReport report;
};

Marked embed(const Mesh& m, const WatermarkParams& p, const Keys& k, bool robust = true, bool hc = true, bool fragile = true) {
  const AnalysisOptions ao = analysis_options(p);
  Hierarchy h = analyze(m, ao);
  EmbedRequest req;
  if (robust) req.robust = kRobust;
  if (hc) req.high_capacity = std::vector<std::uint8_t>(kText.begin(), kText.end());
  req.fragile = fragile;
  Marked out{m, embed_watermarks(h, req, k, p)};
  out.mesh.points = h.levels[0].points;
  return out;
}

struct Extracted {
  RobustExtraction robust;
  HighCapacityExtraction hc;
  FragileVerification fragile;
};

Extracted extract(const Mesh& m, const WatermarkParams& p, const Keys& k) {
  const AnalysisOptions ao = analysis_options(p);
  const Hierarchy h = analyze(m, ao);
  EXPECT_GE(h.num_levels(), 3);
  return {extract_robust(h, static_cast<int>(kRobust.size()), k, p.robust, kRobust), extract_high_capacity(h, k, p.hc),
          verify_fragile(h, k, p.fragile, p.precision)};
}

void expect_all_exact(const Extracted& x, double min_valid_fraction) {
  EXPECT_EQ(x.robust.bits, kRobust);
  EXPECT_DOUBLE_EQ(*x.robust.correlation, 1.0);
  EXPECT_TRUE(x.hc.payload.intact) << x.hc.payload.problem;
  EXPECT_EQ(std::string(x.hc.payload.bytes.begin(), x.hc.payload.bytes.end()), kText);
  const double valid = static_cast<double>(x.fragile.valid_vertices) / (x.fragile.valid_vertices + x.fragile.invalid_vertices);
  EXPECT_GE(valid, min_valid_fraction) << x.fragile.invalid_vertices << " invalid vertices";
}

// Random rotation, translation up to 5 bounding radii, uniform scale in [0.1, 10].
Mesh similarity(const Mesh& m, unsigned seed) { return test::random_similarity(m, seed, 10.0, 5.0); }

Mesh through_file(const Mesh& m, int precision, const std::string& name) {
  const std::string path = test::temp_dir("wm") + "/" + name + ".off";
  WriteOptions wo;
  wo.precision = precision;
  write_mesh(m, path, wo);
  return read_mesh(path);
}

class Watermarks : public testing::TestWithParam<Case> {
 protected:
  WatermarkParams params() const {
    WatermarkParams p;
    p.max_levels = GetParam().max_levels;
    return p;
  }
  Keys key_ = Keys::from_passphrase("correct horse battery staple");
};

TEST_P(Watermarks, NoAttackExtractsExactly) {
  const Mesh m = load_normalized(GetParam().file);
  const Marked w = embed(m, params(), key_);
  EXPECT_LE(w.report.unrepresentable, m.num_vertices() / 200);
  EXPECT_GT(w.report.robust_displacement.max, 0);
  expect_all_exact(extract(w.mesh, params(), key_), 1.0);
}

TEST_P(Watermarks, SurvivesReorderingAndSimilarityThroughAFile) {
  const Mesh m = load_normalized(GetParam().file);
  const Marked w = embed(m, params(), key_);
  for (unsigned seed : {11u, 12u}) {
    const Mesh attacked = through_file(similarity(test::shuffled(w.mesh, seed), seed), 0, "sim" + std::to_string(seed));
    expect_all_exact(extract(attacked, params(), key_), 0.999);
  }
}

TEST_P(Watermarks, SixDigitStorageThenReordering) {
  // ssp_bunny's level-1 WCVs are exactly zero (pure midpoint refinement): the marked ones end up a few grid
  // steps long and a handful of them cannot keep theta at 6 digits (known limitation, docs/precision.md).
  if (GetParam().file.find("ssp_bunny") != std::string::npos) GTEST_SKIP() << "degenerate level-1 WCVs";
  const Mesh m = load_normalized(GetParam().file);
  WatermarkParams p = params();
  p.precision = 6;
  const Marked w = embed(m, p, key_);
  EXPECT_EQ(w.report.unrepresentable, 0);
  const Mesh stored = test::shuffled(through_file(w.mesh, 6, "p6"), 5);
  const Extracted x = extract(stored, p, key_);
  expect_all_exact(x, 0.999);
  EXPECT_EQ(x.fragile.invalid_vertices, 0);
}

TEST_P(Watermarks, PlainSixDigitRoundingBreaksOnlyThePapersFragileMark) {
  // Control for the test above: embedded at full precision then rounded to 6 digits. The paper's scheme
  // (no tolerance) breaks; the default carries the storage tolerance and verifies (docs/fragile.md).
  const Mesh m = load_normalized(GetParam().file);
  WatermarkParams paper = params();
  paper.fragile.paper = true;
  const Marked wp = embed(m, paper, key_, false, false, true);
  EXPECT_GT(extract(through_file(wp.mesh, 6, "plain6p"), paper, key_).fragile.invalid_edges, 0);
  const Marked w = embed(m, params(), key_, false, false, true);
  EXPECT_EQ(extract(through_file(w.mesh, 6, "plain6"), params(), key_).fragile.invalid_vertices, 0);
}

TEST_P(Watermarks, WrongKeysFail) {
  const Mesh m = load_normalized(GetParam().file);
  const Marked w = embed(m, params(), key_);
  double sum_abs = 0;
  for (int i = 0; i < 10; ++i) {
    const Keys wrong = Keys::from_passphrase("wrong key " + std::to_string(i));
    const Extracted x = extract(w.mesh, params(), wrong);
    sum_abs += std::abs(*x.robust.correlation);
    EXPECT_FALSE(x.hc.payload.intact);
    EXPECT_GT(x.fragile.invalid_edges, x.fragile.valid_edges);
  }
  EXPECT_LT(sum_abs / 10, 0.3);
}

TEST_P(Watermarks, EachAloneExtractsAsAllTogether) {
  const Mesh m = load_normalized(GetParam().file);
  const Extracted all = extract(embed(m, params(), key_).mesh, params(), key_);
  const Extracted r = extract(embed(m, params(), key_, true, false, false).mesh, params(), key_);
  const Extracted h = extract(embed(m, params(), key_, false, true, false).mesh, params(), key_);
  const Extracted f = extract(embed(m, params(), key_, false, false, true).mesh, params(), key_);
  EXPECT_EQ(r.robust.bits, all.robust.bits);
  EXPECT_EQ(r.robust.bits, kRobust);
  EXPECT_TRUE(h.hc.payload.intact);
  EXPECT_EQ(h.hc.payload.bytes, all.hc.payload.bytes);
  EXPECT_EQ(f.fragile.invalid_vertices, 0);
  EXPECT_EQ(all.fragile.invalid_vertices, 0);
  // Robust + high-capacity embedded, the fragile check on them alone fails (it was never embedded).
  EXPECT_GT(r.fragile.invalid_edges, 0);
}

// Local noise in a ball holding 10% of the vertices: 95% of the ball flagged and nothing beyond three rings.
// The default mark (storage tolerance) under uniform noise of 1e-5 of the mean centroid distance (issues 19,
// 37); the paper's scheme under its "binary invisible noise" at its own 0.0005% (Fig. 12(b)).
class LocalNoise : public testing::TestWithParam<std::tuple<Case, bool>> {};

TEST_P(LocalNoise, IsLocated) {
  const auto& [mesh_case, paper] = GetParam();
  const Keys key_ = Keys::from_passphrase("local noise");
  WatermarkParams p;
  p.max_levels = mesh_case.max_levels;
  p.fragile.paper = paper;
  const auto params = [&] { return p; };
  const Mesh m = load_normalized(mesh_case.file);
  const Marked w = embed(m, params(), key_);
  // A ball around vertex 0 holding about 10% of the vertices.
  const Vec3 c = w.mesh.points[0];
  std::vector<double> d(w.mesh.points.size());
  for (size_t i = 0; i < d.size(); ++i) d[i] = norm(w.mesh.points[i] - c);
  std::vector<double> sorted = d;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 10, sorted.end());
  const double radius = sorted[sorted.size() / 10];
  Vec3 centre{};
  for (const Vec3& p : w.mesh.points) centre += p;
  centre = centre / static_cast<double>(w.mesh.points.size());
  double mean_dist = 0;
  for (const Vec3& p : w.mesh.points) mean_dist += norm(p - centre);
  mean_dist /= static_cast<double>(w.mesh.points.size());
  const double amp = (paper ? 0.000005 : 0.00001) * mean_dist;  // 0.0005 %, as in Fig. 12(b); 1e-5 (issue 19)
  Mesh attacked = w.mesh;
  // The paper's "binary invisible noise" (every coordinate moves by +-amp) for its scheme; the default mark
  // takes the benchmark's noise, uniform in [-amp, amp] on each coordinate (issue 37), which moves most
  // coordinates by less.
  std::mt19937_64 rng(7);
  std::set<int> inside;
  auto pm = [&] {
    if (paper) return (rng() >> 63) ? amp : -amp;
    return amp * (2.0 * static_cast<double>(rng() >> 11) * 0x1.0p-53 - 1.0);
  };
  for (size_t i = 0; i < d.size(); ++i)
    if (d[i] <= radius) {
      inside.insert(static_cast<int>(i));
      attacked.points[i] += Vec3{pm(), pm(), pm()};
    }
  const Extracted x = extract(attacked, params(), key_);
  int flagged_inside = 0;
  for (int v : inside) flagged_inside += !x.fragile.vertex_valid[v];
  EXPECT_GE(flagged_inside, 0.95 * inside.size()) << flagged_inside << " of " << inside.size() << " flagged";
  RecordProperty("flagged_inside", flagged_inside);
  RecordProperty("ball", static_cast<int>(inside.size()));
  // Ring distance from the ball on the dense mesh.
  const std::vector<int> dist = test::ring_distance(attacked, std::vector<int>(inside.begin(), inside.end()));
  for (size_t i = 0; i < dist.size(); ++i)
    if (!x.fragile.vertex_valid[i]) {
      EXPECT_LE(dist[i], 3) << "vertex " << i << " flagged " << dist[i] << " rings out";
    }
}

INSTANTIATE_TEST_SUITE_P(Shared, LocalNoise,
                         testing::Combine(testing::Values(Case{"semiregular/wtt_reg_bunny_6_18_66_258_1026_4098_16386.off", 4},
                                                          Case{"semiregular/wtt_dragon_500_2000_8000_32000.off", -1},
                                                          Case{"semiregular/ssp_bunny_random_subdiv_s3.obj", -1}),
                                          testing::Bool()),
                         [](const auto& i) {
                           return test::case_name(std::get<0>(i.param).file) + (std::get<1>(i.param) ? "_paper" : "_default");
                         });

INSTANTIATE_TEST_SUITE_P(Shared, Watermarks,
                         testing::Values(Case{"semiregular/wtt_reg_bunny_6_18_66_258_1026_4098_16386.off", 4},
                                         Case{"semiregular/wtt_dragon_500_2000_8000_32000.off", -1},
                                         Case{"semiregular/ssp_bunny_random_subdiv_s3.obj", -1}),
                         [](const auto& i) { return test::case_name(i.param.file); });

TEST(Watermarks, AmbiguousCoarsestLevelIsRefusedForTheRobustMark) {
  const Mesh m = load_normalized("semiregular/wtt_sorted_torusknot-3.off");
  Hierarchy h = analyze(m);  // J = 4; level 4's four decompositions differ by 2e-5 in energy
  EXPECT_LT(h.choice_gap[4], Hierarchy::kAmbiguousGap);
  EmbedRequest req;
  req.robust = kRobust;
  EXPECT_THROW(embed_watermarks(h, req, Keys::from_passphrase("k"), {}), ParameterError);
}

TEST(Watermarks, MarksThatWouldChangeTheChosenDecompositionAreRefused) {
  // With the paper's length sync, the torus knot's level-3 decomposition (no extraordinary vertex: chosen
  // from WCV energies) flips after embedding; the embedder must say so instead of writing an unreadable mark.
  const Mesh m = load_normalized("semiregular/wtt_sorted_torusknot-3.off");
  AnalysisOptions ao;
  ao.max_levels = 3;
  Hierarchy h = analyze(m, ao);
  WatermarkParams p;
  p.max_levels = 3;
  p.robust = paper_robust_mode(p.robust);
  EmbedRequest req;
  req.robust = kRobust;
  try {
    embed_watermarks(h, req, Keys::from_passphrase("k"), p);
    FAIL() << "expected a refusal";
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("--max-levels 2"), std::string::npos) << e.what();
  }
}

// The callback hwm embed writes its output from (issue 24): called once, with level 0 final and the report
// as it stands before the displacements, and the work it returns run once; the same marks as without it;
// its errors come out of the embedding; and a refused decomposition calls it not at all (nothing written).
TEST(Watermarks, TheMarkedCallbackSeesTheFinalPointsOnceAndItsErrorComesOut) {
  const Mesh m = load_normalized("semiregular/wtt_reg_bunny_6_18_66_258_1026_4098_16386.off");
  WatermarkParams p;
  p.max_levels = 4;
  EmbedRequest req;
  req.robust = kRobust;
  req.high_capacity = std::vector<std::uint8_t>(kText.begin(), kText.end());
  req.fragile = true;
  const Keys k = Keys::from_passphrase("callback");
  Hierarchy plain = analyze(m, analysis_options(p));
  const EmbedReport without = embed_watermarks(plain, req, k, p);
  Hierarchy h = analyze(m, analysis_options(p));
  int calls = 0;
  std::vector<Vec3> seen;
  std::vector<Tri> seen_faces;
  EmbedReport so_far_seen;
  int beside_calls = 0;
  const EmbedReport with = embed_watermarks(h, req, k, p, null_progress(),
                                            [&](const Hierarchy& final, const EmbedReport& so_far) -> std::function<void()> {
                                              ++calls;
                                              seen = final.levels[0].points;
                                              seen_faces = final.levels[0].faces;
                                              so_far_seen = so_far;
                                              return [&] { ++beside_calls; };
                                            });
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(beside_calls, 1);
  ASSERT_EQ(seen.size(), plain.levels[0].points.size());
  EXPECT_EQ(std::memcmp(seen.data(), plain.levels[0].points.data(), seen.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(h.levels[0].points.data(), plain.levels[0].points.data(), seen.size() * sizeof(Vec3)), 0);
  EXPECT_EQ(seen_faces, m.faces);
  EXPECT_EQ(so_far_seen.fragile_edges, without.fragile_edges);
  EXPECT_EQ(so_far_seen.robust_edges, without.robust_edges);
  EXPECT_EQ(so_far_seen.hc_used_bits, without.hc_used_bits);
  EXPECT_EQ(so_far_seen.unrepresentable, 0);
  EXPECT_TRUE(so_far_seen.total_field.empty());
  EXPECT_EQ(with.total_displacement.max, without.total_displacement.max);
  EXPECT_EQ(with.robust_displacement.mean, without.robust_displacement.mean);
  EXPECT_EQ(with.fragile_field, without.fragile_field);
  for (int j = 1; j <= h.num_levels(); ++j) {
    ASSERT_EQ(h.details[j].wcv.size(), plain.details[j].wcv.size());
    EXPECT_EQ(std::memcmp(h.details[j].wcv.data(), plain.details[j].wcv.data(), h.details[j].wcv.size() * sizeof(Vec3)), 0)
        << "level " << j;
  }
  // An error of the call itself, and one of the work it leaves, both come out of the embedding.
  for (const bool later : {false, true}) {
    Hierarchy again = analyze(m, analysis_options(p));
    try {
      embed_watermarks(again, req, k, p, null_progress(), [&](const Hierarchy&, const EmbedReport&) -> std::function<void()> {
        if (!later) throw Error("out.off: write failed: disk full");
        return [] { throw Error("out.off: cannot replace file"); };
      });
      FAIL() << "expected the callback's error";
    } catch (const Error& e) {
      EXPECT_STREQ(e.what(), later ? "out.off: cannot replace file" : "out.off: write failed: disk full");
    }
  }
  // Work beside the coarser levels' marks (hwm embed formats its face section there): run once, the marks
  // unchanged, and its error rethrown before level 1 is marked.
  {
    Hierarchy beside = analyze(m, analysis_options(p));
    int runs = 0;
    size_t faces_seen = 0;
    const EmbedReport r = embed_watermarks(beside, req, k, p, null_progress(), {}, [&] {
      ++runs;
      faces_seen = beside.levels[0].faces.size();
    });
    EXPECT_EQ(runs, 1);
    EXPECT_EQ(faces_seen, m.faces.size());
    EXPECT_EQ(std::memcmp(beside.levels[0].points.data(), plain.levels[0].points.data(), seen.size() * sizeof(Vec3)), 0);
    EXPECT_EQ(r.fragile_field, without.fragile_field);
    Hierarchy failing = analyze(m, analysis_options(p));
    bool marked_called = false;
    try {
      embed_watermarks(
          failing, req, k, p, null_progress(),
          [&](const Hierarchy&, const EmbedReport&) -> std::function<void()> {
            marked_called = true;
            return {};
          },
          [] { throw Error("out.off: no memory for the face section"); });
      FAIL() << "expected the error of the work beside the marks";
    } catch (const Error& e) {
      EXPECT_STREQ(e.what(), "out.off: no memory for the face section");
    }
    EXPECT_FALSE(marked_called);
  }
  // The torus knot whose decomposition the marks change: refused before the callback.
  const Mesh knot = load_normalized("semiregular/wtt_sorted_torusknot-3.off");
  WatermarkParams pk;
  pk.max_levels = 3;
  pk.robust = paper_robust_mode(pk.robust);
  Hierarchy hk = analyze(knot, analysis_options(pk));
  EmbedRequest rk;
  rk.robust = kRobust;
  bool called = false;
  EXPECT_THROW(embed_watermarks(hk, rk, k, pk, null_progress(),
                                [&](const Hierarchy&, const EmbedReport&) -> std::function<void()> {
                                  called = true;
                                  return {};
                                }),
               ParameterError);
  EXPECT_FALSE(called);
}

TEST(Watermarks, PayloadTooLargeIsAClearError) {
  const Mesh m = load_normalized("semiregular/wtt_reg_bunny_6_18_66_258_1026_4098_16386.off");
  Hierarchy h = analyze(m);  // J = 6: 12 edges at the coarsest level
  EmbedRequest req;
  req.robust = kRobust;
  const Keys k = Keys::from_passphrase("k");
  EXPECT_THROW(embed_watermarks(h, req, k, {}), ParameterError);
  AnalysisOptions ao;
  ao.max_levels = 4;
  Hierarchy h4 = analyze(m, ao);
  EmbedRequest big;
  big.high_capacity = std::vector<std::uint8_t>(100000, 'x');
  try {
    embed_watermarks(h4, big, k, {});
    ADD_FAILURE();
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("does not fit"), std::string::npos) << e.what();
  }
  EXPECT_THROW(embed_watermarks(h4, EmbedRequest{}, k, {}), ParameterError);
}

// Flat parts have WCVs of norm 0, where the nearest non-negative codeword with the wanted symbol can lie more
// than Delta/2 away: eq. (2) alone would stop in the other symbol's cell. A midpoint-subdivided mesh is all
// flat parts (every WCV is zero); the robust mark must still read back exactly, in both modes.
TEST(Watermarks, RobustMarkOnZeroNormsReadsBack) {
  const Mesh base = load_normalized("semiregular/neuralsubdiv_cartoon_elephant_001_subd0.obj");
  const Mesh m = subdivide(base, SubdivisionScheme::kMidpoint, 2);
  const Hierarchy h = analyze(m);
  ASSERT_EQ(h.num_levels(), 2);
  for (const Vec3& c : h.details[2].wcv) ASSERT_LT(norm(c), 1e-12);
  const Keys k = Keys::from_passphrase("flat");
  for (bool paper : {true, false}) {
    WatermarkParams p;
    if (paper) p.robust = paper_robust_mode(p.robust);
    const Mesh marked = embed(m, p, k, true, false, false).mesh;
    const Extraction x = extract_watermarks(analyze(marked), k, p, 64, kRobust);
    ASSERT_TRUE(x.robust.has_value()) << x.robust_error;
    EXPECT_EQ(*x.robust->ber, 0.0) << (paper ? "paper mode" : "default mode");
  }
}

TEST(Keys, StreamIsSpecifiedBitForBit) {
  // Known answers: a change here breaks extraction of every mark embedded before it.
  const Keys k = Keys::from_passphrase("hwm");
  KeyedStream s(k.get(KeyId::kRob));
  const std::uint64_t first = s.next_u64();
  KeyedStream again(Keys::from_passphrase("hwm").get(KeyId::kRob));
  EXPECT_EQ(again.next_u64(), first);
  EXPECT_NE(KeyedStream(k.get(KeyId::kHc)).next_u64(), first);
  const std::vector<int> p = keyed_permutation(k.get(KeyId::kM1), 32);
  std::vector<int> sorted = p;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 32; ++i) EXPECT_EQ(sorted[i], i);
  double mean = 0;
  for (int i = 0; i < 100000; ++i) mean += s.next_double();
  EXPECT_NEAR(mean / 100000, 0.5, 0.01);
}

TEST(ScalarCosta, CodebookAndSymbols) {
  const ScalarCosta q{1.0, 4, 0.1, 0, 10};
  EXPECT_EQ(q.nearest_index(0.1), 0);
  EXPECT_EQ(q.symbol_of(0.36), 1);
  EXPECT_NEAR(q.nearest_with_symbol(2.0, 3), 1.85, 1e-12);
  EXPECT_NEAR(q.nearest_with_symbol(0.0, 0), 0.1, 1e-12);
  EXPECT_GT(q.margin(0.35), 0);
}

TEST(HighCapacity, PermutationRankRoundTrip) {
  for (int g : {2, 5, 40}) {
    const int bits = permutation_bits(g);
    std::mt19937 rng(g);
    for (int t = 0; t < 20; ++t) {
      Bits b(bits);
      for (auto& x : b) x = rng() & 1;
      const std::vector<int> perm = unrank_permutation(b, g);
      bool in_range = false;
      EXPECT_EQ(rank_permutation(perm, bits, &in_range), b);
      EXPECT_TRUE(in_range);
    }
  }
  EXPECT_EQ(permutation_bits(40), 159);
  // Table I of the paper: 1,2,...,N is the smallest string, 1,2,...,N,N-1 the next.
  EXPECT_EQ(unrank_permutation(Bits(6, 0), 5), (std::vector<int>{1, 2, 3, 4, 5}));
  Bits one(6, 0);
  one.back() = 1;
  EXPECT_EQ(unrank_permutation(one, 5), (std::vector<int>{1, 2, 3, 5, 4}));
}

TEST(Payload, FramingDetectsCorruption) {
  const Key32& key = Keys::from_passphrase("x").get(KeyId::kHc);
  Bits b = frame_payload({'a', 'b', 'c'}, key);
  EXPECT_TRUE(unframe_payload(b, key).intact);
  b[40] ^= 1;
  EXPECT_FALSE(unframe_payload(b, key).intact);
  EXPECT_DOUBLE_EQ(normalized_correlation(bits_from_hex("f0"), bits_from_hex("f0")), 1.0);
  EXPECT_DOUBLE_EQ(normalized_correlation(bits_from_hex("f0"), bits_from_hex("0f")), -1.0);
  EXPECT_THROW(bits_from_hex("xyz"), ParameterError);
}


// A hierarchy truncated to J is the one an analysis stopped at J gives: every level's points and every WCV,
// on meshes with extraordinary vertices and on the all-regular torus knot (whose levels are chosen by energy).
TEST(Levels, TruncatingIsAnalysingToThatDepth) {
  for (const char* rel : {"semiregular/wtt_reg_bunny_6_18_66_258_1026_4098_16386.off", "semiregular/wtt_sorted_torusknot-3.off",
                          "semiregular/ssp_bunny_random_subdiv_s3.obj"}) {
    const Mesh m = read_mesh(test::shared(rel));
    const Hierarchy full = analyze(m);
    for (int J = 1; J < full.num_levels(); ++J) {
      Hierarchy cut = full;
      cut.truncate(J);
      AnalysisOptions ao;
      ao.max_levels = J;
      const Hierarchy direct = analyze(m, ao);
      ASSERT_EQ(cut.num_levels(), direct.num_levels()) << rel << " J = " << J;
      for (int j = 0; j <= J; ++j) {
        EXPECT_EQ(cut.levels[j].points, direct.levels[j].points) << rel << " level " << j;
        EXPECT_EQ(cut.levels[j].faces, direct.levels[j].faces) << rel << " level " << j;
      }
      for (int j = 1; j <= J; ++j) {
        EXPECT_EQ(cut.details[j].edges, direct.details[j].edges) << rel << " level " << j;
        EXPECT_EQ(cut.details[j].wcv, direct.details[j].wcv) << rel << " level " << j;
      }
    }
  }
}

// Max levels automatic: J is the coarsest level with room for the payloads (the bundled bunny's level 6 has
// 12 edges for 64 robust bits: J = 4), and a reading that does not know J finds it, with the robust
// hypotheses of every J tried counted; a wrong key reads nothing at any J.
TEST(Levels, AutomaticLevelsEmbedAndAnyLevelExtraction) {
  const Mesh m = read_mesh(std::string(HWM_SOURCE_DIR) + "/assets/bunny_semiregular.off");
  Hierarchy h = analyze(m);
  ASSERT_EQ(h.num_levels(), 6);
  EmbedRequest req;
  req.robust = kRobust;
  req.high_capacity = std::vector<std::uint8_t>(kText.begin(), kText.end());
  req.fragile = true;
  WatermarkParams p;
  const int J = automatic_levels(h, req, p);
  EXPECT_EQ(J, 4);
  EXPECT_FALSE(robust_fits(h, 5, 64, p.robust));
  EXPECT_TRUE(robust_fits(h, 4, 64, p.robust));
  h.truncate(J);
  const Keys k = Keys::from_passphrase("levels");
  WatermarkParams at = p;
  at.max_levels = J;
  embed_watermarks(h, req, k, at);
  Mesh marked = m;
  marked.points = h.levels[0].points;
  const Hierarchy read = analyze(marked);  // as deep as it goes: 6 levels
  const Extraction x = extract_at_any_level(read, k, p, 64, kRobust);
  EXPECT_EQ(x.levels, 4);
  EXPECT_EQ(x.levels_tried, 3);
  ASSERT_TRUE(x.robust);
  EXPECT_TRUE(x.robust->intact);
  ASSERT_TRUE(x.high_capacity);
  EXPECT_TRUE(x.high_capacity->payload.intact);
  EXPECT_EQ(x.fragile.invalid_vertices, 0);
  // Marked at J = 3 (--max-levels 3): J = 6 and 5 have no room, J = 4 decodes but does not verify, J = 3 does;
  // the hypotheses of J = 4 are in the count of the reading.
  Hierarchy h3 = analyze(m);
  h3.truncate(3);
  WatermarkParams at3 = p;
  at3.max_levels = 3;
  embed_watermarks(h3, req, k, at3);
  Mesh marked3 = m;
  marked3.points = h3.levels[0].points;
  const Hierarchy read3 = analyze(marked3);
  const Extraction x3 = extract_at_any_level(read3, k, p, 64, kRobust);
  EXPECT_EQ(x3.levels, 3);
  EXPECT_EQ(x3.levels_tried, 4);
  ASSERT_TRUE(x3.robust);
  EXPECT_TRUE(x3.robust->intact);
  Hierarchy only3 = read3;
  only3.truncate(3);
  const Extraction once = extract_watermarks(only3, k, p, 64, kRobust);
  EXPECT_GT(x3.robust->hypotheses, once.robust->hypotheses);
  const Extraction wrong = extract_at_any_level(read, Keys::from_passphrase("not the key"), p, 64, kRobust);
  EXPECT_EQ(wrong.levels_tried, 6);
  EXPECT_FALSE(wrong.robust && wrong.robust->intact);
  EXPECT_FALSE(wrong.high_capacity && wrong.high_capacity->payload.intact);
  // A given J reads that J only.
  WatermarkParams given = p;
  given.max_levels = 6;
  EXPECT_EQ(extract_at_any_level(read, k, given, 64, kRobust).levels_tried, 1);
}

}  // namespace
}  // namespace hwm
