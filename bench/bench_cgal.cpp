// The same two-sided distance as BM_HausdorffMetroDefault through CGAL 5.5's AABB tree
// (Polygon_mesh_processing::approximate_Hausdorff_distance, the same number of face samples each way),
// in the same run, for the speed comparison of the metrics issue. Built with -DHWM_BENCH_CGAL=ON.
#include <CGAL/Polygon_mesh_processing/distance.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <benchmark/benchmark.h>

#include "attacks/attacks.h"
#include "bench_meshes.h"
#include "metrics/hausdorff.h"

namespace {

using K = CGAL::Simple_cartesian<double>;
using SM = CGAL::Surface_mesh<K::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

SM to_cgal(const hwm::Mesh& m) {
  SM s;
  std::vector<SM::Vertex_index> v;
  for (const auto& p : m.points) v.push_back(s.add_vertex(K::Point_3(p.x, p.y, p.z)));
  for (const auto& t : m.faces) s.add_face(v[t[0]], v[t[1]], v[t[2]]);
  return s;
}

const hwm::Mesh& noisy() {
  static const hwm::Mesh m = [] {
    hwm::AttackOptions o;
    o.noise = 0.0025;
    return hwm::apply_attacks(hwm::bench::bunny(1), o).mesh;
  }();
  return m;
}

void BM_CgalApproximateHausdorff(benchmark::State& state) {
  const SM a = to_cgal(hwm::bench::bunny(1)), b = to_cgal(noisy());
  const std::size_t n = 10 * a.number_of_faces();
  for (auto _ : state) {
    const double ab = PMP::approximate_Hausdorff_distance<CGAL::Sequential_tag>(
        a, b, CGAL::parameters::number_of_points_on_faces(n).random_seed(1));
    const double ba = PMP::approximate_Hausdorff_distance<CGAL::Sequential_tag>(
        b, a, CGAL::parameters::number_of_points_on_faces(n).random_seed(1));
    benchmark::DoNotOptimize(std::max(ab, ba));
  }
  state.counters["s_per_sample"] = benchmark::Counter(2.0 * n * state.iterations(),
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_CgalApproximateHausdorff)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_HwmHausdorffSameRun(benchmark::State& state) {
  hwm::DistanceOptions o;
  o.threads = static_cast<int>(state.range(0));
  o.vertex_fields = false;
  long long samples = 0;
  for (auto _ : state) {
    const hwm::MeshDistance d = hwm::mesh_distance(hwm::bench::bunny(1), noisy(), o);
    benchmark::DoNotOptimize(d.hd);
    samples = d.ab.samples + d.ba.samples;
  }
  state.counters["s_per_sample"] = benchmark::Counter(static_cast<double>(samples) * state.iterations(),
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_HwmHausdorffSameRun)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
