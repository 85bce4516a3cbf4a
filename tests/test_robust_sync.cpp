// Beyond the paper (docs/robust_sync.md): topology synchronisation, soft decoding and the keyed check /
// convolutional code of the robust payload.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <utility>

#include "attacks/attacks.h"
#include "core/mesh_stats.h"
#include "core/topology.h"
#include "schemes/edge_order.h"
#include "schemes/hierarchical.h"
#include "metrics/hausdorff.h"
#include "schemes/robust_coding.h"
#include "schemes/robust_primitive.h"
#include "attacks/subdivision.h"
#include "test_meshes.h"

namespace hwm {
namespace {

const Bits kPayload = bits_from_hex("c0ffee0123456789");

// An nx x ny grid of unit quads, each split in two, lifted by bend * x * y: a mesh with one boundary loop.
Mesh quad_grid(int nx, int ny, double bend) {
  Mesh grid;
  for (int y = 0; y <= ny; ++y)
    for (int x = 0; x <= nx; ++x) grid.points.push_back({x * 1.0, y * 1.0, bend * x * y});
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      const int a = y * (nx + 1) + x;
      grid.faces.push_back({a, a + 1, a + nx + 2});
      grid.faces.push_back({a, a + nx + 2, a + nx + 1});
    }
  return grid;
}

Mesh bunny() {
  Mesh m = read_mesh(test::shared("semiregular/wtt_reg_bunny_6_18_66_258_1026_4098_16386.off"));
  normalize_to_unit_sphere(m);
  return m;
}

struct Mode {
  const char* name;
  RobustOptions::Sync sync;
  RobustOptions::Ecc ecc;
  bool soft;
};
const Mode kModes[] = {{"paper", RobustOptions::Sync::kLength, RobustOptions::Ecc::kNone, false},
                       {"topology-soft", RobustOptions::Sync::kTopology, RobustOptions::Ecc::kNone, true},
                       {"topology-check", RobustOptions::Sync::kTopology, RobustOptions::Ecc::kCheck, true},
                       {"topology-conv", RobustOptions::Sync::kTopology, RobustOptions::Ecc::kConv, true}};

WatermarkParams params(const Mode& m) {
  WatermarkParams p;
  p.max_levels = 4;
  p.robust.sync = m.sync;
  p.robust.ecc = m.ecc;
  p.robust.soft = m.soft;
  if (!m.soft) p.robust = paper_robust_mode(p.robust);
  return p;
}

Mesh embed(const Mesh& m, const WatermarkParams& p, const Keys& k, const Bits& payload = kPayload) {
  const AnalysisOptions ao = analysis_options(p);
  Hierarchy h = analyze(m, ao);
  EmbedRequest r;
  r.robust = payload;
  embed_watermarks(h, r, k, p);
  Mesh out = m;
  out.points = h.levels[0].points;
  return out;
}

RobustExtraction extract(const Mesh& m, const WatermarkParams& p, const Keys& k, const Bits& expected = kPayload) {
  const AnalysisOptions ao = analysis_options(p);
  return extract_robust(analyze(m, ao), static_cast<int>(expected.size()), k, p.robust, expected);
}

TEST(RobustSync, EveryModeIsExactAfterReorderingAndSimilarity) {
  const Mesh m = bunny();
  const Keys k = Keys::from_passphrase("sync key");
  for (const Mode& mode : kModes) {
    const WatermarkParams p = params(mode);
    const Mesh marked = embed(m, p, k);
    for (int seed = 1; seed <= 3; ++seed) {
      AttackOptions a;
      a.reorder = a.similarity = true;
      a.seed = seed;
      const RobustExtraction x = extract(apply_attacks(marked, a).mesh, p, k);
      EXPECT_EQ(*x.ber, 0.0) << mode.name << " seed " << seed;
      if (mode.ecc != RobustOptions::Ecc::kNone) {
        EXPECT_TRUE(x.intact) << mode.name;
      }
    }
  }
}

TEST(RobustSync, TraversalOrderIgnoresElementOrder) {
  const Mesh m = bunny();
  AnalysisOptions ao;
  ao.max_levels = 4;
  const Hierarchy a = analyze(m, ao), b = analyze(test::shuffled(m, 9), ao);
  const std::vector<int> la = edges_by_length(a, 4), lb = edges_by_length(b, 4);
  const std::vector<int> ta = edges_by_traversal(a, 4, la[0], canonical_seed_reversed(a, 4, la[0]));
  const std::vector<int> tb = edges_by_traversal(b, 4, lb[0], canonical_seed_reversed(b, 4, lb[0]));
  ASSERT_EQ(ta.size(), tb.size());
  for (size_t i = 0; i < ta.size(); ++i) {
    const auto& ea = a.details[4].edges[ta[i]];
    const auto& eb = b.details[4].edges[tb[i]];
    const Vec3 ma = midpoint(a.levels[4].points[ea[0]], a.levels[4].points[ea[1]]);
    const Vec3 mb = midpoint(b.levels[4].points[eb[0]], b.levels[4].points[eb[1]]);
    ASSERT_EQ(ma, mb) << "rank " << i;
  }
}

TEST(RobustSync, AWrongKeyNeverReportsAnIntactPayloadOver250TriesPerMode) {
  const Mesh m = bunny();
  const Keys k = Keys::from_passphrase("right key");
  for (const Mode& mode : kModes) {
    if (mode.ecc == RobustOptions::Ecc::kNone) continue;
    WatermarkParams p = params(mode);
    AnalysisOptions ao;
    ao.max_levels = 4;
    const Hierarchy h = analyze(embed(m, p, k), ao);
    // The geometry as it is (8 synchronisation hypotheses per try); the smoothing hypotheses, 50 more
    // geometries per try, are covered below on a smoothed copy.
    p.robust.unsmooth = 0;
    int intact = 0;
    // 250 keys per mode, 8 hypotheses each (hwm fp-trial runs 10,000 keys; docs/robust_sync.md): a check that
    // let wrong keys through would show in the first few.
    for (int i = 0; i < 250; ++i) {
      const Keys wrong = Keys::from_passphrase("wrong key " + std::to_string(i));
      intact += extract_robust(h, 64, wrong, p.robust).intact;
    }
    EXPECT_EQ(intact, 0) << mode.name;
    EXPECT_TRUE(extract_robust(h, 64, k, p.robust).intact) << mode.name;
  }
}

// hwm fp-trial's reading: extract_robust_keys shares the smoothing hypotheses' geometries between keys and
// must read each key exactly as extract_robust does, counting every hypothesis it decodes.
TEST(RobustSync, ManyKeysAreReadEachAsAloneWithEveryHypothesisCounted) {
  const Mesh m = bunny();
  WatermarkParams p;
  p.max_levels = 4;
  const Keys right = Keys::from_passphrase("right key");
  AnalysisOptions ao;
  ao.max_levels = 4;
  Mesh marked = embed(m, p, right);
  marked = apply_attacks(marked, [] {
             AttackOptions a;
             a.smooth = 3;
             return a;
           }()).mesh;
  const Hierarchy h = analyze(marked, ao);
  p.robust.unsmooth = 6;
  std::vector<Keys> keys = {Keys::from_passphrase("wrong 0"), right, Keys::from_passphrase("wrong 1")};
  const std::vector<RobustExtraction> many = extract_robust_keys(h, 64, keys, p.robust);
  ASSERT_EQ(many.size(), keys.size());
  for (size_t k = 0; k < keys.size(); ++k) {
    const RobustExtraction one = extract_robust(h, 64, keys[k], p.robust);
    EXPECT_EQ(many[k].bits, one.bits) << k;
    EXPECT_EQ(many[k].intact, one.intact) << k;
    EXPECT_EQ(many[k].hypotheses, one.hypotheses) << k;
    EXPECT_EQ(many[k].smoothing_undone, one.smoothing_undone) << k;
    EXPECT_EQ(many[k].score, one.score) << k;
  }
  EXPECT_TRUE(many[1].intact);
  // A wrong key decodes every hypothesis: (1 + 6 undone) geometries x 4 seeds x 2 directions.
  EXPECT_FALSE(many[0].intact);
  EXPECT_EQ(many[0].hypotheses, 7 * 8);
  EXPECT_LE(robust_false_positive_bound(many[0].hypotheses), 56 * std::ldexp(1.0, -40) * 1.0000001);
}

TEST(RobustSync, UndoingSmoothingRecoversThePayloadOnAShallowMesh) {
  // The elephant has J = 2: its coarsest WCVs span four dense edges, and 30 smoothing iterations leave
  // nothing of them (the paper's scheme and ours without the hypotheses read chance).
  Mesh m = read_mesh(test::shared("semiregular/neuralsubdiv_cartoon_elephant_001_subd2.obj"));
  normalize_to_unit_sphere(m);
  WatermarkParams p;
  p.robust.alpha = 0.7;
  const Keys k = Keys::from_passphrase("unsmoothing key");
  const Mesh marked = embed(m, p, k);
  AttackOptions a;
  a.smooth = 30;
  const Mesh smoothed = apply_attacks(marked, a).mesh;
  const RobustExtraction r = extract(smoothed, p, k);
  EXPECT_TRUE(r.intact);
  EXPECT_EQ(*r.correlation, 1.0);
  EXPECT_GT(r.smoothing_undone, 0);
  EXPECT_LE(r.smoothing_undone, 30);
  EXPECT_EQ(extract(marked, p, k).smoothing_undone, 0);  // nothing undone where nothing is needed
  WatermarkParams off = p;
  off.robust.unsmooth = 0;
  const RobustExtraction r0 = extract(smoothed, off, k);
  EXPECT_FALSE(r0.intact);
  EXPECT_LT(*r0.correlation, 0.5);
  // Similarity transforms and reordering commute with the uniform Laplacian: the same recovery.
  AttackOptions moved;
  moved.similarity = true;
  moved.reorder = true;
  moved.seed = 5;
  EXPECT_TRUE(extract(apply_attacks(smoothed, moved).mesh, p, k).intact);
  // A wrong key tries every hypothesis and never verifies.
  const Hierarchy h = analyze(smoothed, analysis_options(p));
  for (int i = 0; i < 30; ++i) {
    const RobustExtraction w = extract_robust(h, 64, Keys::from_passphrase("wrong " + std::to_string(i)), p.robust);
    EXPECT_FALSE(w.intact) << i;
    EXPECT_EQ(w.smoothing_undone, 0);
  }
}

TEST(RobustSync, ThePaperModeUndoesNothing) {
  RobustOptions o;
  EXPECT_GT(o.unsmooth, 0);
  EXPECT_FALSE(is_paper_mode(o));
  const RobustOptions paper = paper_robust_mode(o);
  EXPECT_EQ(paper.unsmooth, 0);
  EXPECT_TRUE(is_paper_mode(paper));
}

TEST(RobustSync, TopologySyncSurvivesNoiseThatBreaksTheLengthSort) {
  const Mesh m = bunny();
  double corr[2] = {0, 0};
  int n = 0;
  for (int key = 0; key < 3; ++key) {
    const Keys k = Keys::from_passphrase("noise key " + std::to_string(key));
    for (int mi = 0; mi < 2; ++mi) {
      const WatermarkParams p = params(kModes[mi]);
      const Mesh marked = embed(m, p, k);
      for (int seed = 1; seed <= 2; ++seed) {
        AttackOptions a;
        a.noise = 0.0025;
        a.seed = seed;
        corr[mi] += *extract(apply_attacks(marked, a).mesh, p, k).correlation;
        n += mi == 0;
      }
    }
  }
  corr[0] /= n, corr[1] /= n;
  EXPECT_GT(corr[1], 0.85) << "topology sync, soft decoding";
  EXPECT_GT(corr[1], corr[0] + 0.2) << "paper " << corr[0] << ", topology " << corr[1];
}

// The smoothed primitive's balls and gains come from connectivity alone: the same after reordering the
// vertices and faces (the gains are exact dyadic sums), each gain in (0, 1), and the primitive scales with
// the mesh.
TEST(SmoothedPrimitive, GainsDependOnConnectivityOnlyAndTheValueScalesWithTheMesh) {
  const Mesh m = bunny();
  AnalysisOptions ao;
  ao.max_levels = 4;
  const Hierarchy h = analyze(m, ao);
  ASSERT_EQ(auto_smoothing_rings(4), 3);
  const SmoothedPrimitive sp(h, 3);
  const int n = static_cast<int>(h.details[4].edges.size());
  std::vector<double> gains(n);
  for (int e = 0; e < n; ++e) {
    gains[e] = sp.gain(e);
    EXPECT_GT(gains[e], 0.3);
    EXPECT_LT(gains[e], 1.0);
  }
  AttackOptions a;
  a.reorder = true;
  a.seed = 5;
  const Hierarchy hr = analyze(apply_attacks(m, a).mesh, ao);
  const SmoothedPrimitive spr(hr, 3);
  EXPECT_EQ(spr.mean_gain(), sp.mean_gain());
  std::vector<double> gr(n);
  for (int e = 0; e < n; ++e) gr[e] = spr.gain(e);
  std::sort(gains.begin(), gains.end());
  std::sort(gr.begin(), gr.end());
  EXPECT_EQ(gr, gains);
  Mesh big = m;
  for (Vec3& p : big.points) p = p * 2.5;
  const Hierarchy hb = analyze(big, ao);
  const SmoothedPrimitive spb(hb, 3);
  const std::vector<Vec3> v = sp.vectors(h.levels[0].points), vb = spb.vectors(hb.levels[0].points);
  for (int e = 0; e < n; e += 17) EXPECT_NEAR(norm(vb[e]), 2.5 * norm(v[e]), 1e-12);
}

// Each gain is what it says: the primitive's response to a unit move of its own WCV, with every other WCV and
// the base mesh at zero. The hat is synthesised through the hierarchy and read through vectors(); its values
// are dyadic and the means the same divisions, so the two agree to the bit, at several depths and ring counts
// and on a mesh with boundary.
TEST(SmoothedPrimitive, GainsAreTheSynthesisedHatReadThroughTheBalls) {
  const Mesh grid = quad_grid(16, 16, 0.02);  // Loop-subdivided below: boundary loops at every level
  const std::pair<Mesh, int> cases[] = {{bunny(), 4}, {bunny(), 3}, {subdivide(grid, SubdivisionScheme::kLoop, 3), 3}};
  for (const auto& [mesh, levels] : cases) {
    AnalysisOptions ao;
    ao.max_levels = levels;
    const Hierarchy h = analyze(mesh, ao);
    ASSERT_EQ(h.num_levels(), levels);
    const int J = levels, n = static_cast<int>(h.details[J].edges.size());
    for (const int rings : {1, 3, 6}) {
      const SmoothedPrimitive sp(h, rings);
      for (int e = 0; e < n; e += std::max(1, n / 40)) {
        Hierarchy hat = h;
        for (Vec3& p : hat.levels[J].points) p = Vec3{};
        for (int j = 1; j <= J; ++j)
          for (size_t f = 0; f < hat.details[j].wcv.size(); ++f) hat.set_wcv(j, static_cast<int>(f), Vec3{});
        hat.set_wcv(J, e, Vec3{1, 0, 0});
        hat.synthesize(J, 0);
        const double read = sp.vectors(hat.levels[0].points)[e].x;
        EXPECT_EQ(read, sp.gain(e)) << "J = " << J << ", rings " << rings << ", edge " << e;
      }
    }
  }
}

// More rings than the hat of a coarsest WCV reaches leave the mark no effect on the primitive (the mean gain
// falls to zero and below): refused by name before any work, where 8 rings at J = 3 used to run forever.
TEST(SmoothedPrimitive, RingsBeyondTheHatsReachAreRefused) {
  const Mesh m = bunny();
  AnalysisOptions ao;
  ao.max_levels = 3;
  const Hierarchy h = analyze(m, ao);
  ASSERT_EQ(h.num_levels(), 3);
  const Keys k = Keys::from_passphrase("rings");
  RobustOptions o;
  o.primitive = RobustOptions::Primitive::kSmoothed;
  for (const int rings : {1, 4}) {
    o.rings = rings;
    EXPECT_GE(plan_robust(h, 64, k, o).smooth->mean_gain(), kMinSmoothedGain) << rings << " rings";
  }
  for (const int rings : {6, 8, 24}) {
    o.rings = rings;
    try {
      plan_robust(h, 64, k, o);
      FAIL() << rings << " rings were accepted";
    } catch (const ParameterError& e) {
      EXPECT_NE(std::string(e.what()).find("--robust-rings " + std::to_string(rings) + " is too many at J = 3"),
                std::string::npos)
          << e.what();
    }
  }
  WatermarkParams p;
  p.max_levels = 3;
  p.robust.rings = 8;
  Hierarchy marked = analyze(m, ao);
  EmbedRequest req;
  req.robust = kPayload;
  EXPECT_THROW(embed_watermarks(marked, req, k, p), ParameterError);
}

// The primitive takes its rings from the opposite half-edges the analysis keeps, or from validation's (issue
// 24: the input's connectivity is built once per command): the same balls, gains and vectors, bit for bit,
// as from a connectivity built afresh, and the same rings from Topology::adopt as from Topology::build, on
// a closed mesh and on one with boundary loops.
TEST(SmoothedPrimitive, KeptOppositesGiveWhatAFreshConnectivityGives) {
  const Mesh m = bunny();
  AnalysisOptions ao;
  ao.max_levels = 4;
  std::vector<int> validated;
  validate_mesh(m, "bunny", &validated);
  const Hierarchy h = analyze(m, ao, null_progress(), validated);
  ASSERT_EQ(h.opposites, validated);
  Hierarchy fresh = h;
  fresh.opposites.clear();
  const SmoothedPrimitive kept(h, 3), built(fresh, 3);
  const std::vector<Vec3> a = kept.vectors(h.levels[0].points), b = built.vectors(h.levels[0].points);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)), 0);
  for (size_t e = 0; e < a.size(); ++e) EXPECT_EQ(kept.gain(static_cast<int>(e)), built.gain(static_cast<int>(e)));
  const Mesh grid = quad_grid(12, 9, 0.01);  // one boundary loop
  for (const Mesh& mesh : {m, grid}) {
    Topology t;
    ASSERT_EQ(t.build(mesh.faces, mesh.num_vertices(), true).kind, TopologyIssue::kNone);
    Topology adopted;
    const std::vector<int> opp = Topology(t).take_opposites();
    adopted.adopt(mesh.faces, mesh.num_vertices(), opp);
    ASSERT_EQ(adopted.num_halfedges(), t.num_halfedges());
    const Topology::Rings r1 = t.rings(), r2 = adopted.rings();
    EXPECT_EQ(r1.offset, r2.offset);
    EXPECT_EQ(r1.vertex, r2.vertex);
    EXPECT_EQ(r1.boundary, r2.boundary);
    EXPECT_EQ(t.count_boundary_loops(), adopted.count_boundary_loops());
  }
}

// At J = 5 (the shared bunny Loop-subdivided once: 65k vertices, 192 coarsest edges), 0.5% noise and 7-bit
// quantisation leave the payload exact with the smoothed primitive (the default) and not with the paper's
// norm, at no more embedding distortion (the docs' evaluation: 1.00 / 1.00 against 0.83 / 0.84).
TEST(RobustSync, TheSmoothedPrimitiveSurvivesWhatTheNormDoesNotAtTheSameDistortion) {
  Mesh m = subdivide(bunny(), SubdivisionScheme::kLoop, 1);
  normalize_to_unit_sphere(m);
  const Keys k = Keys::from_passphrase("hwm eval key");
  WatermarkParams smoothed;
  smoothed.max_levels = 5;
  ASSERT_EQ(smoothed.robust.primitive, RobustOptions::Primitive::kSmoothed);
  WatermarkParams plain = smoothed;
  plain.robust.primitive = RobustOptions::Primitive::kNorm;
  const Mesh ms = embed(m, smoothed, k), mn = embed(m, plain, k);
  DistanceOptions dop;
  dop.vertex_fields = false;
  EXPECT_LE(mesh_distance(m, ms, dop).mrms, 1.02 * mesh_distance(m, mn, dop).mrms);
  const RobustExtraction clean = extract(ms, smoothed, k);
  EXPECT_EQ(*clean.ber, 0.0);
  EXPECT_TRUE(clean.checked) << "192 edges at J = 5: one copy of the code";
  EXPECT_TRUE(clean.intact);
  double cs = 0, cn = 0;
  for (int attack = 0; attack < 2; ++attack)
    for (int seed = 1; seed <= 2; ++seed) {
      AttackOptions a;
      a.seed = seed;
      if (attack == 0) a.noise = 0.005;
      else a.quantize = 7;
      const RobustExtraction x = extract(apply_attacks(ms, a).mesh, smoothed, k);
      cs += *x.correlation / 4;
      EXPECT_EQ(x.intact, *x.correlation == 1.0);
      cn += *extract(apply_attacks(mn, a).mesh, plain, k).correlation / 4;
    }
  EXPECT_GE(cs, 0.98);
  EXPECT_LT(cn, 0.95);
}

TEST(RobustSync, TheDefaultCodesThePayloadWhereTheEdgesAllowAndReportsItIntact) {
  // The dragon's coarsest level has 1500 edges: room for eight repetitions of the 188 coded bits.
  Mesh m = read_mesh(test::shared("semiregular/wtt_dragon_500_2000_8000_32000.off"));
  normalize_to_unit_sphere(m);
  WatermarkParams p;  // defaults: topology sync, soft decoding, automatic code
  const Keys k = Keys::from_passphrase("auto key");
  const Mesh marked = embed(m, p, k);
  for (int seed = 1; seed <= 3; ++seed) {
    AttackOptions a;
    a.noise = 0.0025;
    a.reorder = true;
    a.seed = seed;
    const RobustExtraction x = extract(apply_attacks(marked, a).mesh, p, k);
    EXPECT_TRUE(x.checked);
    EXPECT_TRUE(x.intact) << "seed " << seed;
    EXPECT_EQ(*x.correlation, 1.0);
  }
  // The bunny at J = 4 has 192 edges; capped to 150 (128 marked) there is no room for the 188 coded bits, so
  // no code and no intact report.
  const Mesh b = bunny();
  WatermarkParams pb;
  pb.max_levels = 4;
  pb.robust.max_edges = 150;
  const RobustExtraction xb = extract(embed(b, pb, k), pb, k);
  EXPECT_FALSE(xb.checked);
  EXPECT_EQ(*xb.correlation, 1.0);
}

// Every mode marks the paper's number of edges, the usable ones in whole groups of R, so that the modes are
// compared at the same embedding distortion; the automatic code is chosen on that count.
TEST(RobustSync, EveryModeMarksThePaperNumberOfEdges) {
  Mesh m = read_mesh(test::shared("semiregular/wtt_dragon_500_2000_8000_32000.off"));
  normalize_to_unit_sphere(m);
  const Hierarchy h = analyze(m);
  const Keys k = Keys::from_passphrase("edge count key");
  ASSERT_EQ(h.details[h.num_levels()].edges.size(), 1500u);
  for (const Mode& mode : kModes) {
    const RobustPlan plan = plan_robust(h, 64, k, params(mode).robust);
    EXPECT_EQ(plan.used, 1472) << mode.name;  // 23 groups of 64
  }
  RobustOptions o;  // automatic code: two copies of the 220 coded bits need 440 marked edges, of the 165
  o.max_edges = 383;  // punctured ones 330
  const RobustPlan below = plan_robust(h, 64, k, o);
  EXPECT_EQ(below.used, 320);
  EXPECT_EQ(below.ecc, RobustOptions::Ecc::kNone);
  o.max_edges = 384;
  const RobustPlan punctured = plan_robust(h, 64, k, o);
  EXPECT_EQ(punctured.used, 384);
  EXPECT_EQ(punctured.ecc, RobustOptions::Ecc::kConv);
  EXPECT_TRUE(punctured.punctured);
  EXPECT_EQ(punctured.symbols, 165);
  o.max_edges = 448;
  const RobustPlan at = plan_robust(h, 64, k, o);
  EXPECT_EQ(at.used, 448);
  EXPECT_EQ(at.ecc, RobustOptions::Ecc::kConv);
  EXPECT_FALSE(at.punctured);
  EXPECT_EQ(at.symbols, 220);
  // One copy where the smoothed primitive averages over 3 rings or more (J >= 4): the rate 1/2 code from 220
  // marked edges, the punctured one from 165 (the 192 edges of the paper-scale meshes and the 16k bunny).
  using E = RobustOptions::Ecc;
  EXPECT_EQ(resolve_ecc(E::kAuto, 220, 64, 3), E::kConv);
  EXPECT_FALSE(choose_robust_code(E::kAuto, 220, 64, 3).punctured);
  EXPECT_EQ(resolve_ecc(E::kAuto, 192, 64, 6), E::kConv);
  EXPECT_TRUE(choose_robust_code(E::kAuto, 192, 64, 6).punctured);
  EXPECT_EQ(resolve_ecc(E::kAuto, 192, 64, 3), E::kConv);
  EXPECT_EQ(resolve_ecc(E::kAuto, 192, 64, 2), E::kNone);
  EXPECT_EQ(resolve_ecc(E::kAuto, 192, 64, 0), E::kNone);
  EXPECT_EQ(resolve_ecc(E::kAuto, 164, 64, 6), E::kNone);
  EXPECT_EQ(resolve_ecc(E::kAuto, 165, 64, 6), E::kConv);
  // An explicit conv is punctured only where rate 1/2 does not fit.
  EXPECT_FALSE(choose_robust_code(E::kConv, 220, 64, 0).punctured);
  EXPECT_TRUE(choose_robust_code(E::kConv, 219, 64, 0).punctured);
  EXPECT_EQ(robust_coded_bits(64), 220);
  EXPECT_EQ(robust_coded_bits(64, true), 165);
  EXPECT_EQ(robust_coded_bits(32, true), 117);  // 156 at rate 1/2
  // The bound every accepted setting keeps: (1 + 60 undone) x 8 seeds x 2 directions + 61 informed.
  EXPECT_LE(robust_false_positive_bound(61 * 16 + 61), 1e-9);
}

TEST(RobustCoding, ConvolutionalCodeCorrectsErrorsAndDetectsGarbage) {
  Key32 key{};
  key[0] = 7;
  const Bits code = encode_robust(kPayload, key);
  ASSERT_EQ(static_cast<int>(code.size()), robust_coded_bits(64));
  std::vector<double> soft(code.size());
  for (size_t i = 0; i < code.size(); ++i) soft[i] = code[i] ? 1.0 : -1.0;
  for (size_t i = 0; i < soft.size(); i += 9) soft[i] = -soft[i];  // 11% of the coded bits flipped
  const RobustDecoded d = decode_robust(soft, 64, key);
  EXPECT_TRUE(d.intact);
  EXPECT_EQ(d.payload, kPayload);
  KeyedStream s(seed_key(3));
  for (double& x : soft) x = s.uniform(-1, 1);
  EXPECT_FALSE(decode_robust(soft, 64, key).intact);
}

TEST(RobustCoding, PuncturedCodeCorrectsErrorsAndDetectsGarbage) {
  Key32 key{};
  key[0] = 9;
  const Bits full = encode_robust(kPayload, key);
  const Bits code = encode_robust(kPayload, key, true);
  ASSERT_EQ(static_cast<int>(code.size()), robust_coded_bits(64, true));
  // The punctured code is the rate 1/2 code without every fourth bit.
  for (size_t i = 0, k = 0; i < full.size(); ++i)
    if (i % 4 != 3) {
      EXPECT_EQ(code[k++], full[i]) << i;
    }
  std::vector<double> soft(code.size());
  for (size_t i = 0; i < code.size(); ++i) soft[i] = code[i] ? 1.0 : -1.0;
  for (size_t i = 0; i < soft.size(); i += 20) soft[i] = -soft[i];  // 5% of the sent bits flipped
  const RobustDecoded d = decode_robust(soft, 64, key, true);
  EXPECT_TRUE(d.intact);
  EXPECT_EQ(d.payload, kPayload);
  EXPECT_THROW(decode_robust(soft, 64, key, false), Error);  // the wrong length for rate 1/2
  KeyedStream s(seed_key(4));
  for (double& x : soft) x = s.uniform(-1, 1);
  EXPECT_FALSE(decode_robust(soft, 64, key, true).intact);
}

}  // namespace
}  // namespace hwm
