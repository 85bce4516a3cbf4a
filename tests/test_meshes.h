// Shared test fixtures: paths to the real meshes in ../shared/meshes and small helpers (random
// reordering, temporary folders). Tests fail, not skip, when ../shared is missing: CI has it.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/topology.h"
#include "io/mesh_io.h"

namespace hwm::test {

inline std::string shared(const std::string& rel) {
  const std::string p = std::string(HWM_SHARED_DIR) + "/meshes/" + rel;
  if (!std::filesystem::exists(p)) ADD_FAILURE() << "missing test mesh " << p << " (../shared must be beside the checkout)";
  return p;
}

struct MeshCase {
  std::string file;
  int levels;
};

// Every semiregular mesh in ../shared with the J that ../shared/meshes/README.md gives.
inline std::vector<MeshCase> semiregular_cases() {
  return {{"semiregular/wtt_reg_bunny_6_18_66_258_1026_4098_16386.off", 6},
          {"semiregular/wtt_dragon_500_2000_8000_32000.off", 3},
          {"semiregular/wtt_sorted_torusknot-3.off", 4},
          {"semiregular/ssp_bunny_random_subdiv_s3.obj", 3},
          {"semiregular/neuralsubdiv_cartoon_elephant_001_subd2.obj", 2},
          {"semiregular/neuralsubdiv_cartoon_elephant_001_subd0.obj", 0},
          {"semiregular/fixtures/wtt_ico_12_42_162_642.off", 3},
          {"semiregular/fixtures/wtt_tetra_4_10_34_130.off", 3},
          {"semiregular/fixtures/wtt_torus_12_48_192.off", 2},
          {"semiregular/fixtures/wtt_hat_13_37_121.off", 2},
          {"semiregular/fixtures/wtt_strip_64_192_640.off", 2}};
}

// Randomly permutes vertices, faces and each face's starting corner (orientation kept).
inline Mesh shuffled(const Mesh& m, unsigned seed, std::vector<int>* new_of_old = nullptr) {
  std::mt19937 rng(seed);
  std::vector<int> perm(m.num_vertices());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);  // perm[old] = new
  Mesh out;
  out.points.resize(m.points.size());
  for (int v = 0; v < m.num_vertices(); ++v) out.points[perm[v]] = m.points[v];
  out.faces = m.faces;
  std::shuffle(out.faces.begin(), out.faces.end(), rng);
  for (Tri& t : out.faces) {
    for (int& v : t) v = perm[v];
    std::rotate(t.begin(), t.begin() + rng() % 3, t.end());
  }
  if (new_of_old) *new_of_old = perm;
  return out;
}

// A random rotation (axis and angle), a uniform scale of scale_base^u for u in [-1, 1], then a translation of
// up to `translation` (each coordinate within translation / sqrt(3)).
inline Mesh random_similarity(const Mesh& m, unsigned seed, double scale_base, double translation) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Vec3 axis;
  do axis = {u(rng), u(rng), u(rng)};
  while (norm(axis) < 0.1 || norm(axis) > 1);
  axis = normalized(axis);
  const double angle = 3.14159265358979323846 * u(rng);
  const double scale = std::pow(scale_base, u(rng));
  const Vec3 t = Vec3{u(rng), u(rng), u(rng)} * translation / std::sqrt(3.0);
  Mesh out = m;
  const double c = std::cos(angle), s = std::sin(angle);
  for (Vec3& p : out.points) {
    const Vec3 r = p * c + cross(axis, p) * s + axis * (dot(axis, p) * (1 - c));  // Rodrigues
    p = r * scale + t;
  }
  return out;
}

// Ring distance of every vertex from a set of seed vertices on `m`'s connectivity (-1: unreached).
inline std::vector<int> ring_distance(const Mesh& m, const std::vector<int>& seeds) {
  Topology topo;
  topo.build(m.faces, m.num_vertices(), false);
  std::vector<int> dist(m.num_vertices(), -1), queue, ring;
  for (int v : seeds)
    if (dist[v] < 0) {
      dist[v] = 0;
      queue.push_back(v);
    }
  for (size_t q = 0; q < queue.size(); ++q) {
    ring.clear();
    topo.ring(queue[q], ring);
    for (int n : ring)
      if (dist[n] < 0) {
        dist[n] = dist[queue[q]] + 1;
        queue.push_back(n);
      }
  }
  return dist;
}

// A test name from a mesh path: the first max_len characters of its stem, non-alphanumerics as '_'.
inline std::string case_name(const std::string& path, std::size_t max_len = 14) {
  std::string n = std::filesystem::path(path).stem().string().substr(0, max_len);
  for (char& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
}

// The same for a parameterised mesh case, from the whole stem.
inline std::string mesh_case_name(const testing::TestParamInfo<MeshCase>& info) {
  return case_name(info.param.file, std::string::npos);
}

inline std::string temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("hwm_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}

}  // namespace hwm::test
