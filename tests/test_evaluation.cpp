#include <gtest/gtest.h>

#include <cmath>

#include "eval/evaluation.h"
#include "test_meshes.h"

namespace hwm {
namespace {

EvalOptions small_options(int threads) {
  EvalOptions o;
  o.params.max_levels = 4;
  o.threads = threads;
  o.grid = default_grid(false);
  for (GridLevel& g : o.grid) g.seeds = std::min(g.seeds, 2);
  o.roc_runs = 4;
  o.samples = 20000;
  o.compare = paper_robust_mode(o.params.robust);
  // Fewer smoothing hypotheses than the default 50: every wrong-key ROC run tries them all, and these tests
  // are about the grid and its threads (the hypotheses have their own tests).
  o.params.robust.unsmooth = 10;
  o.connectivity.clear();  // the informed rows have their own test below
  return o;
}

TEST(Evaluation, SameNumbersWhateverTheThreadCount) {
  const Mesh m = read_mesh(test::shared("semiregular/wtt_reg_bunny_6_18_66_258_1026_4098_16386.off"));
  // A third of the grid, one seed per row: what is compared is the threads' effect, not the grid.
  auto options = [](int threads) {
    EvalOptions o = small_options(threads);
    std::vector<GridLevel> kept;
    for (size_t i = 0; i < o.grid.size(); i += 3) kept.push_back(o.grid[i]);
    for (GridLevel& g : kept) g.seeds = 1;
    o.grid = kept;
    return o;
  };
  const EvalResult a = evaluate(m, options(1)), b = evaluate(m, options(2));
  ASSERT_GE(a.rows.size(), 3u);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (size_t i = 0; i < a.rows.size(); ++i) {
    EXPECT_EQ(a.rows[i].correlation, b.rows[i].correlation) << a.rows[i].label;
    EXPECT_EQ(a.rows[i].mrms, b.rows[i].mrms) << a.rows[i].label;
    EXPECT_EQ(a.rows[i].msdm, b.rows[i].msdm) << a.rows[i].label;
  }
  ASSERT_EQ(a.roc.size(), b.roc.size());
  for (size_t i = 0; i < a.roc.size(); ++i) EXPECT_EQ(a.roc[i].right, b.roc[i].right);
}

TEST(Evaluation, ThePaperGridBehavesAsTheTablesSay) {
  const Mesh m = read_mesh(test::shared("semiregular/wtt_reg_bunny_6_18_66_258_1026_4098_16386.off"));
  const EvalResult r = evaluate(m, small_options(0));
  EXPECT_EQ(r.correlation, 1.0);
  EXPECT_TRUE(r.hc_intact);
  EXPECT_EQ(r.fragile_invalid, 0);
  EXPECT_GT(r.mrms, 0);
  // Content-preserving attacks keep everything; noise and smoothing lower the correlation with their strength
  // (strictly for the paper's scheme, which the harness compares with; the default may stay at 1), and the
  // default is at least as good as the paper's scheme on every row where the latter is above chance.
  EXPECT_EQ(r.rows[0].correlation, 1.0);
  EXPECT_EQ(r.rows[1].correlation, 1.0);
  EXPECT_EQ(r.rows[1].fragile_invalid, 0.0);
  EXPECT_GT(r.rows[2].compare_correlation, r.rows[4].compare_correlation);  // noise 0.05% > 0.5%
  EXPECT_GT(r.rows[5].compare_correlation, r.rows[7].compare_correlation);  // smoothing 10 > 50
  EXPECT_GE(r.rows[2].correlation, r.rows[4].correlation);
  EXPECT_GE(r.rows[5].correlation, r.rows[7].correlation);
  for (const EvalRow& row : r.rows)
    if (!row.structure_lost && row.compare_correlation > 0.3) EXPECT_GE(row.correlation, row.compare_correlation) << row.label;
  EXPECT_LT(r.rows[2].mrms, r.rows[4].mrms);
  // The right key separates from the wrong one under weak noise.
  ASSERT_FALSE(r.roc.empty());
  EXPECT_GT(r.roc[0].mean_right, r.roc[0].mean_wrong + 0.5);
  EXPECT_LT(r.roc[0].eer, 1e-3);
  // The fits never have less spread than the correlation's resolution for R = 64, so the EER stays finite.
  for (const RocCurve& c : r.roc) {
    EXPECT_GE(c.sd_right, 2.0 / 64 / std::sqrt(12.0) - 1e-15) << c.attack;
    EXPECT_GE(c.sd_wrong, 2.0 / 64 / std::sqrt(12.0) - 1e-15) << c.attack;
    EXPECT_GT(c.eer, 0) << c.attack;
  }
}

TEST(Evaluation, ConnectivityAttacksAreReadInformedWhereTheBlindRouteLosesTheStructure) {
  const Mesh m = read_mesh(test::shared("semiregular/wtt_dragon_500_2000_8000_32000.off"));
  EvalOptions o;
  o.grid.clear();
  o.roc = false;
  o.samples = 20000;
  o.compare = paper_robust_mode(o.params.robust);
  o.connectivity.clear();
  for (const GridLevel& g : connectivity_grid())
    if (g.label == "simplify 50%" || g.label == "crop 30%") o.connectivity.push_back(g);
  ASSERT_EQ(o.connectivity.size(), 2u);
  const EvalResult r = evaluate(m, o);
  ASSERT_EQ(r.connectivity.size(), 2u);
  for (const ConnectivityRow& c : r.connectivity) {
    EXPECT_TRUE(c.structure_lost) << c.label;
    EXPECT_EQ(c.informed_correlation, 1.0) << c.label;
    EXPECT_TRUE(c.informed_intact) << c.label;
    EXPECT_EQ(c.blind_correlation, 0.0) << c.label;
    EXPECT_EQ(c.compare_blind_correlation, 0.0) << c.label;
  }
  EXPECT_EQ(r.connectivity[0].erased_edges, 0);
  EXPECT_GT(r.connectivity[1].erased_edges, 0);
}

}  // namespace
}  // namespace hwm
