// OSMesa (llvmpipe) render of a 1M-triangle mesh at 1920 x 1080: the shared dragon, Loop-subdivided twice
// (1.02M triangles), smooth shading with a heatmap and colour bar, offscreen framebuffer read back.
#include <benchmark/benchmark.h>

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

}  // namespace
