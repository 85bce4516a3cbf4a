// The coded high-capacity mark (schemes/hc_coded.h, docs/high_capacity.md): its layout and noise model, and
// its payload read back through what pipelines do to positions, on the bundled bunny (where the issue measured
// the permutation code) and on the SSP bunny, which the scheme was not tuned on; wrong keys and unmarked
// meshes never read intact; the paper's permutation code stays reachable and is as fragile as the paper says.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "attacks/attacks.h"
#include "io/mesh_io.h"
#include "schemes/hierarchical.h"
#include "test_meshes.h"

namespace hwm {
namespace {

const std::string kText64 = "(c) 2026 ACME Meshworks - licence L-4711, do not redistribute !!";
const Bits kRobust = bits_from_hex("c0ffee0123456789");

std::vector<std::uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }

struct Marked {
  Mesh mesh;
  EmbedReport report;
};

Marked embed_all(const Mesh& m, const WatermarkParams& p, const Keys& k, const std::string& text) {
  Hierarchy h = analyze(m, analysis_options(p));
  EmbedRequest req;
  set_robust_payload(req, kRobust, RobustKind::kHex, p.robust);
  req.high_capacity = bytes(text);
  req.fragile = true;
  WatermarkParams q = p;  // J as hwm embed chooses it: the coarsest level with room for the payloads
  if (const std::string why = no_level_fits(h, req, p); !why.empty()) throw ParameterError(why);
  q.max_levels = automatic_levels(h, req, p);
  h.truncate(q.max_levels);
  Marked out{m, embed_watermarks(h, req, k, q)};
  out.mesh.points = h.levels[0].points;
  return out;
}

// The high-capacity reading of `m` at J = `levels` (the coded mark lives at level 2 whatever J is).
HighCapacityExtraction read_hc(const Mesh& m, const WatermarkParams& p, const Keys& k, int levels) {
  Hierarchy h = analyze(m, analysis_options(p));
  if (h.num_levels() < levels) return {};
  h.truncate(levels);
  try {
    return extract_high_capacity(h, k, p.hc);
  } catch (const Error& e) {
    HighCapacityExtraction x;
    x.payload.problem = e.what();
    return x;
  }
}

Mesh attacked(const Mesh& m, AttackOptions a, std::uint64_t seed = 3) {
  a.seed = seed;
  return apply_attacks(m, a).mesh;
}

AttackOptions noise(double a) {
  AttackOptions o;
  o.noise = a;
  return o;
}
AttackOptions bbox(int bits) {
  AttackOptions o;
  o.quantize = bits;
  o.quantize_mode = QuantizeMode::kBBox;
  return o;
}

Mesh bunny() { return read_mesh(std::string(HWM_SOURCE_DIR) + "/assets/bunny_semiregular.off"); }

TEST(CodedLayout, ShortPayloadsTakeTheInnerCodeAndLongOnesMoreBitsPerEdge) {
  const CodedLayout s = coded_layout(3072, 64);
  ASSERT_TRUE(s.fits);
  EXPECT_TRUE(s.convolutional);
  EXPECT_EQ(s.symbol_bits, 1);
  EXPECT_EQ(s.data_bytes, std::vector<int>{72});  // the text and its 8-byte check: one RS codeword
  EXPECT_EQ(s.symbols, 2 * (8 * (72 + kCodedParity) + 6));
  const int cap = coded_capacity_bytes(3072);
  const CodedLayout l = coded_layout(3072, cap);
  ASSERT_TRUE(l.fits);
  EXPECT_FALSE(l.convolutional);
  EXPECT_EQ(l.symbol_bits, 4);
  EXPECT_FALSE(coded_layout(3072, cap + 1).fits);
  // At least half of the paper's capacity on the same edges (G = 40: 159 bits per 40 edges).
  EXPECT_GE(8 * cap, (3072 / 40) * 159 / 2);
}

TEST(CodedLayout, TheModelGrowsWithNoiseAndTheStepIsTheSmallestThatMeetsTheTarget) {
  const CodedLayout l = coded_layout(3072, 64);
  double last = 0;
  for (double sigma : {1e-6, 1e-4, 2e-4, 4e-4, 8e-4}) {
    const double p = coded_failure_probability(l, 0.003, sigma);
    EXPECT_GE(p, last);
    last = p;
  }
  EXPECT_LT(coded_failure_probability(l, 0.003, 1e-6), 1e-9);
  EXPECT_GT(last, 0.5);
  const int k = choose_step_index(l, 0.003, 12, 1.0);
  ASSERT_GE(k, 0);
  CodedLayout t = l;
  t.step_index = k;
  EXPECT_LE(coded_failure_probability(t, 0.003, 1.1 * quantization_sigma(12, 1.0)), 1e-3);
  if (k < (1 << kCodedStepBits) - 1) {
    t.step_index = k + 1;
    EXPECT_GT(coded_failure_probability(t, 0.003, 1.1 * quantization_sigma(12, 1.0)), 1e-3);
  }
  // The embedder's choice spends less displacement than the whole way at k: it moves part of the way (the
  // compensation) at a step where the model still passes, where the header's copies leave the payload room.
  CodedLayout c = l;
  ASSERT_TRUE(choose_step(c, 0.003, 12, 1.0));
  EXPECT_LT(c.compensation, 1);
  EXPECT_GE(c.compensation, 0.55);
  EXPECT_LE(c.step_index, k);
  EXPECT_LT(std::pow(c.compensation * coded_step_factor(c.step_index), 2), std::pow(coded_step_factor(k), 2));
  EXPECT_LE(coded_failure_probability(c, 0.003, 1.1 * quantization_sigma(12, 1.0)), 1e-3);
  // Self-noise costs robustness at a fixed step.
  t.step_index = k;
  c.step_index = k;
  EXPECT_GE(coded_failure_probability(c, 0.003, 1.1 * quantization_sigma(12, 1.0)),
            coded_failure_probability(t, 0.003, 1.1 * quantization_sigma(12, 1.0)));
  // An unreachable target keeps the cap at the whole way.
  CodedLayout u = l;
  EXPECT_FALSE(choose_step(u, 0.003, 4, 1.0, 20));
  EXPECT_EQ(u.step_index, 20);
  EXPECT_EQ(u.compensation, 1);
  // Fewer bits of quantisation, less capacity.
  EXPECT_GE(coded_capacity_at(3072, 0.003, 14, 1.0), coded_capacity_at(3072, 0.003, 12, 1.0));
  EXPECT_GE(coded_capacity_at(3072, 0.003, 12, 1.0), coded_capacity_at(3072, 0.003, 10, 1.0));
}

struct Survival {
  const char* what;
  AttackOptions attack;
};

std::vector<Survival> pipeline_attacks() {
  AttackOptions sim;
  sim.similarity = sim.reorder = true;
  sim.precision = 7;
  return {{"uniform noise 0.005%", noise(0.00005)},
          {"bbox quantisation 14 bits", bbox(14)},
          {"bbox quantisation 12 bits", bbox(12)},
          {"similarity + reordering at 7 digits", sim}};
}

class CodedMeshes : public ::testing::TestWithParam<std::string> {};

Mesh load_case(const std::string& name) {
  return name == "bunny" ? bunny() : read_mesh(test::shared("semiregular/" + name));
}
WatermarkParams case_params(const std::string&) { return WatermarkParams{}; }

TEST_P(CodedMeshes, A64ByteTextSurvivesWhatPipelinesDoToPositions) {
  const Keys k = Keys::from_passphrase("owner key");
  const WatermarkParams p = case_params(GetParam());
  const Marked w = embed_all(load_case(GetParam()), p, k, kText64);
  EXPECT_EQ(w.report.hc.scheme, HighCapacityOptions::Scheme::kCoded);
  EXPECT_TRUE(w.report.hc.target_met);
  EXPECT_GE(w.report.hc.survives.quantize_bits, 1);
  EXPECT_LE(w.report.hc.survives.quantize_bits, 12);
  const HighCapacityExtraction clean = read_hc(w.mesh, p, k, w.report.levels);
  ASSERT_TRUE(clean.payload.intact) << clean.payload.problem;
  EXPECT_EQ(std::string(clean.payload.bytes.begin(), clean.payload.bytes.end()), kText64);
  EXPECT_LE(clean.false_positive_bound, 1e-9);
  for (const Survival& s : pipeline_attacks()) {
    const HighCapacityExtraction x = read_hc(attacked(w.mesh, s.attack), p, k, w.report.levels);
    EXPECT_TRUE(x.payload.intact) << s.what << ": " << x.payload.problem;
    EXPECT_EQ(std::string(x.payload.bytes.begin(), x.payload.bytes.end()), kText64) << s.what;
  }
}

TEST_P(CodedMeshes, WrongKeysAndUnmarkedMeshesNeverReadIntact) {
  const WatermarkParams p = case_params(GetParam());
  const Mesh m = load_case(GetParam());
  const Marked w = embed_all(m, p, Keys::from_passphrase("owner key"), kText64);
  for (int i = 0; i < 20; ++i) {
    const HighCapacityExtraction x = read_hc(w.mesh, p, Keys::from_passphrase("wrong " + std::to_string(i)), w.report.levels);
    EXPECT_FALSE(x.payload.intact);
    EXPECT_LE(x.false_positive_bound, 1e-9);
    EXPECT_GE(x.hypotheses, 2);
  }
  EXPECT_FALSE(read_hc(m, p, Keys::from_passphrase("owner key"), w.report.levels).payload.intact);
}

INSTANTIATE_TEST_SUITE_P(Meshes, CodedMeshes, ::testing::Values("bunny", "ssp_bunny_random_subdiv_s3.obj"),
                         [](const auto& info) { return info.param == "bunny" ? std::string("bundled_bunny") : std::string("ssp_bunny"); });

TEST(CodedHighCapacity, AStrongerSettingSurvivesStrongerNoiseAndItsCapacityIsStated) {
  const Keys k = Keys::from_passphrase("owner key");
  WatermarkParams p;
  p.hc.robustness = 11;
  p.hc.step = 0.006;
  const Mesh m = bunny();
  const Marked w = embed_all(m, p, k, kText64);
  EXPECT_TRUE(w.report.hc.target_met);
  EXPECT_GE(w.report.hc_capacity_bits, 8 * 64);
  // Read with the defaults: the header names the step, the extractor needs no --hc-step.
  for (const Survival& s : {Survival{"noise 0.05%", noise(0.0005)}, Survival{"bbox 11 bits", bbox(11)}}) {
    const HighCapacityExtraction x = read_hc(attacked(w.mesh, s.attack), WatermarkParams{}, k, w.report.levels);
    EXPECT_TRUE(x.payload.intact) << s.what << ": " << x.payload.problem;
  }
  // A payload longer than that capacity is refused with the capacity named.
  try {
    embed_all(m, p, k, std::string(static_cast<size_t>(w.report.hc_capacity_bits / 8 + 1), 'x'));
    ADD_FAILURE() << "a payload beyond the capacity at 11 bits was embedded";
  } catch (const ParameterError& e) {
    const std::string why = e.what();
    EXPECT_NE(why.find(std::to_string(w.report.hc_capacity_bits)), std::string::npos) << why;
  }
}

TEST(CodedHighCapacity, ALocalAttackCostsSymbolsNotTheFrame) {
  const Keys k = Keys::from_passphrase("owner key");
  const WatermarkParams p;
  const Marked w = embed_all(bunny(), p, k, kText64);
  AttackOptions a;
  a.local_noise = 0.01;  // 1% noise, far beyond what the mark survives, on a patch around one vertex
  a.region.center = 100;
  a.region.radius = 0.12;
  const HighCapacityExtraction x = read_hc(attacked(w.mesh, a), p, k, w.report.levels);
  EXPECT_TRUE(x.payload.intact) << x.payload.problem;
}

TEST(PaperHighCapacity, StaysReachableAndIsAsFragileAsThePaperSays) {
  const Keys k = Keys::from_passphrase("owner key");
  WatermarkParams p;
  p.hc.scheme = HighCapacityOptions::Scheme::kPaper;
  const Marked w = embed_all(bunny(), p, k, kText64);
  EXPECT_EQ(w.report.hc_group, 40);
  EXPECT_TRUE(read_hc(w.mesh, p, k, w.report.levels).payload.intact);
  EXPECT_FALSE(read_hc(attacked(w.mesh, bbox(12)), p, k, w.report.levels).payload.intact);
  // The coded reader does not take the permutation code for its own.
  EXPECT_FALSE(read_hc(w.mesh, WatermarkParams{}, k, w.report.levels).payload.intact);
}

}  // namespace
}  // namespace hwm
