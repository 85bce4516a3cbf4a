// Metro-style surface distances (Cignoni, Rocchini, Scopigno 1998), the MRMS and HD columns of the
// paper's Tables III-VI: samples on one mesh, exact closest points on the other through TriangleBvh.
// Metro sampling reproduces Metro 4.07's default (vertices, then edges, then "similar triangles" face
// samples, about 10 x F in all); area sampling spreads N stratified random samples by area.
// docs/metrics.md gives the definitions.
#pragma once

#include <cstdint>
#include <vector>

#include "core/mesh.h"
#include "core/progress.h"

namespace hwm {

enum class SamplingMode { kMetro, kArea };

struct DistanceOptions {
  SamplingMode sampling = SamplingMode::kMetro;
  long long samples = 0;   // 0: Metro's 10 x max(F_A, F_B); area mode: 2,000,000
  int threads = 0;         // 0: every core; the numbers do not depend on it
  bool vertex_fields = true;  // per-vertex distances of A to B and of B to A (for heatmaps)
};

struct OneSidedDistance {
  double max = 0, mean = 0, rms = 0;
  long long samples = 0;
};

struct MeshDistance {
  OneSidedDistance ab, ba;
  double hd = 0, mrms = 0;   // max(max_ab, max_ba), max(rms_ab, rms_ba)
  double bbox_diagonal = 0;  // of A
  std::vector<double> field_a, field_b;
};

// The sample points of `from` (exposed for tests and the benchmark).
std::vector<Vec3> surface_samples(const Mesh& from, SamplingMode mode, long long samples);

// Stratified area samples: each face gets its share of `samples` by area (fractions carried from face to
// face), placed uniformly in the face from the ChaCha20 stream seed_key(seed), stream 1. `normals`, when not
// null, receives each sample's unit face normal. A mesh without area gives its vertices (zero normals).
// Area sampling of the distances uses kAreaSamplingSeed; the remesher its own seed.
constexpr std::uint64_t kAreaSamplingSeed = 0x6d6574726fULL;
std::vector<Vec3> area_samples(const Mesh& m, long long samples, std::uint64_t seed, std::vector<Vec3>* normals = nullptr);

MeshDistance mesh_distance(const Mesh& a, const Mesh& b, const DistanceOptions& o = {},
                           Progress& progress = null_progress());

// Distance from each point to the surface (exact, parallel, deterministic).
std::vector<double> distances_to_surface(const std::vector<Vec3>& points, const class TriangleBvh& surface,
                                         int threads = 0);

}  // namespace hwm
