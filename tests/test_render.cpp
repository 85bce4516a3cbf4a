// Rendering through OSMesa at a fixed size, against golden PNGs: a heatmap with its colour bar, and the
// authentication map after a local attack (Fig. 12). Also the renderer's buffer and range contracts.
#include <gtest/gtest.h>
#include <cmath>

#include "engine/colorbar.h"
#include "engine/colormap.h"
#include "engine/osmesa_context.h"
#include "engine/renderer.h"
#include "batch/eval_report.h"
#include "render/scene.h"
#include "render_support.h"
#include "session/session.h"
#include "test_meshes.h"

namespace hwm {
namespace {

class Render : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    gl_ = new engine::OsmesaContext();
    renderer_ = new engine::MeshRenderer();
    app::Settings s;
    s.params.max_levels = 4;
    const Mesh m = read_mesh(std::string(HWM_SOURCE_DIR) + "/assets/bunny_semiregular.off");
    embedded_ = new app::Embedded(app::embed_mesh(m, s));
    AttackOptions a;
    a.local_noise = 0.002;
    a.region.center = 4165;
    a.region.radius = 0.15;
    a.seed = 2;
    attacked_ = new AttackResult(apply_attacks(embedded_->mesh, a));
    checked_ = new app::MarksRead(app::read_marks(attacked_->mesh, s));
  }
  static void TearDownTestSuite() {
    delete checked_;
    delete attacked_;
    delete embedded_;
    delete renderer_;
    delete gl_;
  }
  static engine::Camera camera() {
    app::RenderSpec spec;
    spec.yaw = 30;
    return app::spec_camera(*renderer_, spec);
  }
  static engine::OsmesaContext* gl_;
  static engine::MeshRenderer* renderer_;
  static app::Embedded* embedded_;
  static AttackResult* attacked_;
  static app::MarksRead* checked_;
};
engine::OsmesaContext* Render::gl_ = nullptr;
engine::MeshRenderer* Render::renderer_ = nullptr;
app::Embedded* Render::embedded_ = nullptr;
AttackResult* Render::attacked_ = nullptr;
app::MarksRead* Render::checked_ = nullptr;

TEST_F(Render, HeatmapWithColourBarMatchesGolden) {
  app::upload_mesh(*renderer_, embedded_->mesh);
  const std::vector<float> field = app::to_floats(embedded_->report.total_field);
  renderer_->set_scalars(field);
  engine::RenderStyle st;
  st.scalars = true;
  st.colorbar = true;
  st.colorbar_title = "displacement";
  st.range = engine::ScalarRange{}.resolve(field);
  test::expect_matches_golden(renderer_->render_offscreen(camera(), st, 480, 320), "heatmap_colorbar");
}

TEST_F(Render, AuthenticationMapAfterLocalAttackMatchesGolden) {
  ASSERT_GT(checked_->extraction.fragile.invalid_vertices, 0);
  app::upload_mesh(*renderer_, attacked_->mesh);
  renderer_->set_scalars(checked_->invalid);
  engine::RenderStyle st;
  st.scalars = true;
  st.colorbar = true;
  st.colorbar_title = "authentication";
  st.colormap = engine::Colormap::kAuthentication;
  st.range = engine::kAuthRange;
  const engine::Image img = renderer_->render_offscreen(camera(), st, 480, 320);
  int red = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* p = img.at(x, y);
      red += p[0] > 120 && p[1] < 60 && p[2] < 60;
    }
  EXPECT_GT(red, 100) << "the tampered ear should show red";
  test::expect_matches_golden(img, "authentication_local");
}

TEST_F(Render, ScalarChangeReuploadsOnlyTheScalarBuffer) {
  app::upload_mesh(*renderer_, embedded_->mesh);
  const int meshes = renderer_->mesh_uploads(), scalars = renderer_->scalar_uploads();
  renderer_->set_scalars(app::to_floats(embedded_->report.robust_field));
  renderer_->set_scalars(app::to_floats(embedded_->report.fragile_field));
  EXPECT_EQ(renderer_->mesh_uploads(), meshes);
  EXPECT_EQ(renderer_->scalar_uploads(), scalars + 2);
  EXPECT_THROW(renderer_->set_scalars(std::vector<float>(3, 0.0f)), std::invalid_argument);
}

// The viewer's cached draw: the mesh is drawn again only when the camera, the style, the size or the
// uploaded buffers change.
TEST_F(Render, CachedDrawRedrawsOnlyWhenSomethingShownChanges) {
  app::upload_mesh(*renderer_, embedded_->mesh);
  engine::Camera cam = camera();
  engine::RenderStyle st;
  const int draws = renderer_->mesh_draws();
  EXPECT_TRUE(renderer_->draw_cached(cam, st, 0, 0, 64, 48, 64, 48));
  EXPECT_FALSE(renderer_->draw_cached(cam, st, 0, 0, 64, 48, 64, 48));
  EXPECT_FALSE(renderer_->draw_cached(cam, st, 8, 4, 64, 48, 80, 60)) << "moved on the screen, the same picture";
  EXPECT_EQ(renderer_->mesh_draws(), draws + 1);
  cam.orbit(10, 0);
  EXPECT_TRUE(renderer_->draw_cached(cam, st, 0, 0, 64, 48, 64, 48));
  st.wireframe = true;
  EXPECT_TRUE(renderer_->draw_cached(cam, st, 0, 0, 64, 48, 64, 48));
  st.colorbar_title = "only the bar's title";  // not part of the mesh's picture
  EXPECT_FALSE(renderer_->draw_cached(cam, st, 0, 0, 64, 48, 64, 48));
  renderer_->set_scalars(app::to_floats(embedded_->report.total_field));
  EXPECT_TRUE(renderer_->draw_cached(cam, st, 0, 0, 64, 48, 64, 48));
  renderer_->clear_scalars();
  EXPECT_TRUE(renderer_->draw_cached(cam, st, 0, 0, 64, 48, 64, 48));
  EXPECT_TRUE(renderer_->draw_cached(cam, st, 0, 0, 70, 48, 70, 48)) << "a new size";
  app::upload_mesh(*renderer_, attacked_->mesh);
  EXPECT_TRUE(renderer_->draw_cached(cam, st, 0, 0, 70, 48, 70, 48)) << "a new mesh";
  EXPECT_FALSE(renderer_->draw_cached(cam, st, 0, 0, 70, 48, 70, 48));
  EXPECT_EQ(renderer_->mesh_draws(), draws + 7);
}

// The proxy drawn while the viewer's camera moves: a coarser level of the hierarchy over level 0's vertices.
TEST_F(Render, CoarseProxyIsACoarserLevelOverTheSameVertices) {
  const Mesh m = read_mesh(std::string(HWM_SOURCE_DIR) + "/assets/bunny_semiregular.off");
  const Hierarchy h = analyze(m);
  ASSERT_GE(h.num_levels(), 3);
  EXPECT_TRUE(app::coarse_proxy(h, m.faces.size()).empty()) << "no proxy for a mesh that small";
  const std::vector<unsigned> idx = app::coarse_proxy(h, 2048);
  int level = 1;
  while (h.levels[level].faces.size() > 2048) ++level;
  ASSERT_EQ(idx.size(), 3 * h.levels[level].faces.size());
  for (size_t f = 0; f < h.levels[level].faces.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      ASSERT_LT(idx[3 * f + k], m.points.size());
      const Vec3 a = m.points[idx[3 * f + k]], b = h.levels[level].points[h.levels[level].faces[f][k]];
      ASSERT_TRUE(a.x == b.x && a.y == b.y && a.z == b.z) << "face " << f << " corner " << k;
    }
  EXPECT_TRUE(app::coarse_proxy(h, 3).empty()) << "no level is that coarse";

  app::upload_mesh(*renderer_, m);
  EXPECT_FALSE(renderer_->has_proxy());
  EXPECT_THROW(renderer_->set_proxy({0, 1, static_cast<unsigned>(m.points.size())}), std::invalid_argument);
  renderer_->set_proxy(idx);
  ASSERT_TRUE(renderer_->has_proxy());
  const engine::Camera cam = camera();
  const engine::RenderStyle st;
  const int coarse = renderer_->coarse_draws(), draws = renderer_->mesh_draws();
  EXPECT_TRUE(renderer_->draw_cached(cam, st, 0, 0, 64, 48, 64, 48, true));
  EXPECT_FALSE(renderer_->draw_cached(cam, st, 0, 0, 64, 48, 64, 48, true));
  EXPECT_TRUE(renderer_->draw_cached(cam, st, 0, 0, 64, 48, 64, 48, false)) << "the full mesh once the camera stops";
  EXPECT_EQ(renderer_->coarse_draws(), coarse + 1);
  EXPECT_EQ(renderer_->mesh_draws(), draws + 2);
  app::upload_mesh(*renderer_, m);
  EXPECT_FALSE(renderer_->has_proxy()) << "a new mesh drops the proxy";
}

TEST_F(Render, TransparentBackgroundAndAnySize) {
  app::upload_mesh(*renderer_, embedded_->mesh);
  renderer_->clear_scalars();
  const engine::Image img = renderer_->render_offscreen(camera(), engine::RenderStyle{}, 333, 111, true);
  EXPECT_EQ(img.width, 333);
  EXPECT_EQ(img.height, 111);
  EXPECT_EQ(img.at(0, 0)[3], 0);                 // background corner
  EXPECT_EQ(img.at(333 / 2, 111 / 2)[3], 255);   // the mesh in the middle
}

TEST(Colormap, RangesAndTicks) {
  engine::ScalarRange r;
  EXPECT_EQ(r.resolve({-1, 3}), (std::array<float, 2>{-1, 3}));
  r.mode = engine::ScalarRange::Mode::kSymmetric;
  EXPECT_EQ(r.resolve({-1, 3}), (std::array<float, 2>{-3, 3}));
  r.mode = engine::ScalarRange::Mode::kFixed;
  r.lo = 0, r.hi = 0.5f;
  EXPECT_EQ(r.resolve({-1, 3}), (std::array<float, 2>{0, 0.5f}));
  const std::vector<double> t = engine::nice_ticks(0, 0.0027);
  ASSERT_GE(t.size(), 3u);
  EXPECT_DOUBLE_EQ(t.front(), 0);
  EXPECT_LE(t.back(), 0.0027);
  EXPECT_EQ(engine::colormap_color(engine::Colormap::kAuthentication, 0), (engine::Rgb{255, 255, 255}));
  EXPECT_EQ(engine::colormap_color(engine::Colormap::kViridis, 0), (engine::Rgb{68, 1, 84}));
}

TEST(Camera, SavesAndRestoresAsJson) {
  engine::Camera c;
  c.fit({0, 0, 0}, {1, 2, 3});
  c.orbit(30, -10);
  c.zoom(1.5f);
  engine::Camera d;
  d.from_json(c.to_json());
  EXPECT_EQ(d.to_json(), c.to_json());
  EXPECT_THROW(d.from_json(nlohmann::json{{"distance", -1}}), std::invalid_argument);
}

}  // namespace
}  // namespace hwm

namespace hwm {
namespace {

// Issue 22: roc.png showed no curve (every one lay below its 1e-8 floor), cut its legend and had no y label.
// Two curves with EERs of 1e-12 and 1e-3 must both be drawn inside the plot, the legend must fit, and both
// axes must carry their label.
TEST(RocPlot, ShowsEveryCurveWithLabelledAxes) {
  auto curve = [](const std::string& name, double eer) {
    RocCurve c;
    c.attack = name;
    c.eer = eer;
    // A straight line through (eer, eer) on log-log axes, from P_fp = 1 down to P_fn = 1.
    const double le = std::log10(eer);
    for (int i = 0; i <= 100; ++i) {
      const double t = le * (2.0 * i / 100.0);  // log10 P_fp from 0 to 2 le
      c.points.push_back({0.0, std::pow(10.0, t), std::pow(10.0, 2 * le - t)});
    }
    return c;
  };
  const std::vector<RocCurve> curves = {curve("smoothing 50 (a long attack name)", 1e-12), curve("noise 0.5%", 1e-3)};
  const engine::Image img = app::roc_plot(curves);
  auto count = [&](int r, int g, int b, int x0, int x1, int y0, int y1) {
    int n = 0;
    for (int y = std::max(0, y0); y < std::min(img.height, y1); ++y)
      for (int x = std::max(0, x0); x < std::min(img.width, x1); ++x) {
        const std::uint8_t* p = img.at(x, y);
        n += std::abs(p[0] - r) < 8 && std::abs(p[1] - g) < 8 && std::abs(p[2] - b) < 8;
      }
    return n;
  };
  const int L = 90, T = 60, plot = 560;
  // Both curves inside the plot area (the colours of the first two legend entries).
  EXPECT_GT(count(31, 119, 180, L + 2, L + plot, T, T + plot - 2), 200);
  EXPECT_GT(count(255, 127, 14, L + 2, L + plot, T, T + plot - 2), 200);
  engine::write_png(img, testing::TempDir() + "roc_plot.png");
  // The legend fits: its text ends before the right border, with nothing in the last 10 columns.
  EXPECT_EQ(count(20, 20, 20, img.width - 10, img.width, 0, img.height), 0);
  EXPECT_GT(count(20, 20, 20, L + plot + 40, img.width, T, T + 60), 50);
  // Axis labels: ink under the x axis' tick labels, and above the plot for the y axis.
  EXPECT_GT(count(20, 20, 20, L, L + plot, img.height - 35, img.height - 5), 100);
  EXPECT_GT(count(20, 20, 20, 0, L + plot, T - 25, T - 5), 100);
}

}  // namespace
}  // namespace hwm
