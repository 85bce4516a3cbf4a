// OSMesa (llvmpipe) render of a 1M-triangle mesh at 1920 x 1080: the shared dragon, Loop-subdivided twice
// (1.02M triangles), smooth shading with a heatmap and colour bar, offscreen framebuffer read back. And the
// viewer's frame at 1M vertices (the bunny subdivided three times, 2.1M triangles) in its 1280 x 800 part:
// the cached picture of an idle frame, a full redraw, and the coarse proxy drawn while the camera moves.
#include <benchmark/benchmark.h>
#include <glad/gl.h>

#include "bench_meshes.h"
#include "engine/osmesa_context.h"
#include "engine/renderer.h"
#include "render/scene.h"

namespace {

void BM_OsmesaRender1MTriangles1080p(benchmark::State& state) {
  hwm::engine::OsmesaContext gl;
  hwm::engine::MeshRenderer r;
  const hwm::Mesh m = hwm::subdivide(hwm::bench::shared_mesh("semiregular/wtt_dragon_500_2000_8000_32000.off"),
                                     hwm::SubdivisionScheme::kLoop, 2);
  hwm::app::upload_mesh(r, m);
  std::vector<float> field(m.points.size());
  for (size_t i = 0; i < field.size(); ++i) field[i] = static_cast<float>(m.points[i].y);
  r.set_scalars(field);
  hwm::engine::RenderStyle st;
  st.scalars = true;
  st.colorbar = true;
  st.range = hwm::engine::ScalarRange{}.resolve(field);
  hwm::app::RenderSpec spec;
  const hwm::engine::Camera cam = hwm::app::spec_camera(r, spec);
  state.counters["triangles"] = m.num_faces();
  for (auto _ : state) {
    const hwm::engine::Image img = r.render_offscreen(cam, st, 1920, 1080);
    benchmark::DoNotOptimize(img.rgba.data());
  }
}
BENCHMARK(BM_OsmesaRender1MTriangles1080p)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

// Arg 0: nothing changed (the cached picture); 1: the camera turned, full mesh; 2: turned, coarse proxy.
void BM_ViewerFrame1M(benchmark::State& state) {
  const int mode = static_cast<int>(state.range(0));
  hwm::engine::OsmesaContext gl;
  hwm::engine::MeshRenderer r;
  const hwm::Mesh& m = hwm::bench::bunny(3);
  hwm::app::upload_mesh(r, m);
  const std::vector<unsigned> proxy = hwm::app::coarse_proxy(hwm::analyze(m), 65536);
  r.set_proxy(proxy);  // as the viewer makes it (kProxyFaces)
  hwm::engine::RenderStyle st;
  hwm::app::RenderSpec spec;
  hwm::engine::Camera cam = hwm::app::spec_camera(r, spec);
  r.draw_cached(cam, st, 0, 0, 1280, 800, 1280, 800);
  glFinish();
  for (auto _ : state) {
    if (mode > 0) cam.orbit(1, 0);
    r.draw_cached(cam, st, 0, 0, 1280, 800, 1280, 800, mode == 2);
    glFinish();
  }
  state.counters["triangles"] = static_cast<double>(mode == 2 ? proxy.size() / 3 : m.faces.size());
}
BENCHMARK(BM_ViewerFrame1M)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

}  // namespace
