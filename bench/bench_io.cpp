// Mesh file I/O against OpenMesh 9's own reader and writer, in the same run, on the same file (issue: speed):
// the 16k bunny Loop-subdivided once (65,538 vertices, an OFF of about 6 MB at shortest round-trip digits).
// hwm reads with validation (manifold, finite) and writes atomically (temporary file, fsync, rename);
// OpenMesh reads without either, and writes at its default precision.
#include <benchmark/benchmark.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <filesystem>

#include "bench_meshes.h"
#include "io/mesh_io.h"

namespace {

struct DoubleTraits : OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

const std::string& off_file() { return hwm::bench::bunny_file(1); }

void BM_ReadOff_hwm(benchmark::State& state) {
  const std::string& p = off_file();
  for (auto _ : state) benchmark::DoNotOptimize(hwm::read_mesh(p).points.data());
  state.counters["MB"] = std::filesystem::file_size(p) / 1e6;
}
BENCHMARK(BM_ReadOff_hwm)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ReadOff_OpenMesh(benchmark::State& state) {
  const std::string& p = off_file();
  omerr().disable();
  for (auto _ : state) {
    OMesh om;
    OpenMesh::IO::read_mesh(om, p);
    benchmark::DoNotOptimize(om.n_vertices());
  }
}
BENCHMARK(BM_ReadOff_OpenMesh)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_WriteOff_hwm(benchmark::State& state) {
  const hwm::Mesh& m = hwm::bench::bunny(1);
  const std::string p = off_file() + ".out.off";
  for (auto _ : state) hwm::write_mesh(m, p);
}
BENCHMARK(BM_WriteOff_hwm)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_WriteOff_OpenMesh(benchmark::State& state) {
  OMesh om;
  OpenMesh::IO::read_mesh(om, off_file());
  const std::string p = off_file() + ".om.off";
  for (auto _ : state) OpenMesh::IO::write_mesh(om, p);
}
BENCHMARK(BM_WriteOff_OpenMesh)->Unit(benchmark::kMillisecond)->UseRealTime();

// hwm normalize's work in one process: read, normalise, write.
void BM_NormalizeInProcess_hwm(benchmark::State& state) {
  const std::string& p = off_file();
  const std::string out = p + ".n.off";
  for (auto _ : state) {
    hwm::Mesh m = hwm::read_mesh(p);
    hwm::normalize_to_unit_sphere(m);
    hwm::write_mesh(m, out);
  }
}
BENCHMARK(BM_NormalizeInProcess_hwm)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ReadWrite_OpenMesh(benchmark::State& state) {
  const std::string& p = off_file();
  const std::string out = p + ".omrw.off";
  for (auto _ : state) {
    OMesh om;
    OpenMesh::IO::read_mesh(om, p);
    OpenMesh::IO::write_mesh(om, out);
  }
}
BENCHMARK(BM_ReadWrite_OpenMesh)->Unit(benchmark::kMillisecond)->UseRealTime();

// Welding (issue 39), which every read now does: on a mesh without copies (what BM_ReadOff_hwm pays), and
// on the same mesh as a triangle soup (three vertices per face), against the read itself in the same run.
void BM_Weld_NoCopies(benchmark::State& state) {
  static const hwm::Mesh m = hwm::read_mesh(off_file());
  for (auto _ : state) {
    hwm::Mesh copy = m;
    hwm::weld_mesh(copy, {});
    benchmark::DoNotOptimize(copy.points.data());
  }
}
BENCHMARK(BM_Weld_NoCopies)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Weld_Soup(benchmark::State& state) {
  static const hwm::Mesh soup = [] {
    const hwm::Mesh m = hwm::read_mesh(off_file());
    hwm::Mesh s;
    for (const hwm::Tri& t : m.faces) {
      const int b = s.num_vertices();
      for (int v : t) s.points.push_back(m.points[v]);
      s.faces.push_back({b, b + 1, b + 2});
    }
    return s;
  }();
  for (auto _ : state) {
    hwm::Mesh copy = soup;
    hwm::weld_mesh(copy, {});
    benchmark::DoNotOptimize(copy.points.data());
  }
  state.counters["file_vertices"] = static_cast<double>(soup.points.size());
}
BENCHMARK(BM_Weld_Soup)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
