// Informed extraction against attacks made by other tools (issue 18's acceptance, docs/informed.md): Open3D's
// quadric decimation, vertex clustering and Loop subdivision, CGAL's isotropic remeshing, OpenMesh's modified
// butterfly, cropping by a random plane, each after a random similarity and vertex reordering and written at
// 7 significant digits. None of these operators is used by the tests or was used to tune the method.
//
//   hwm_informed_stress KEY MESH... [--original]   (prints a Markdown table; --original: the reference is the
//                                                  unwatermarked mesh instead of the watermarked one)
//   hwm_informed_stress --false-claims N MESH [--max-levels J]
//       N keys: each embeds into MESH, then reads the unwatermarked MESH against that watermarked copy with the
//       right key (the original registered to its own watermarked copy); prints how many read intact and the
//       mean and spread of the correlations.
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>

#include <OpenMesh/Tools/Subdivider/Uniform/ModifiedButterFlyT.hh>

#include <open3d/geometry/TriangleMesh.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <random>

#include "attacks/attacks.h"
#include "informed/informed.h"
#include "io/mesh_io.h"
#include "core/openmesh_bridge.h"
#include "schemes/hierarchical.h"

using namespace hwm;

namespace {

open3d::geometry::TriangleMesh to_o3d(const Mesh& m) {
  open3d::geometry::TriangleMesh t;
  for (const Vec3& p : m.points) t.vertices_.emplace_back(p.x, p.y, p.z);
  for (const Tri& f : m.faces) t.triangles_.emplace_back(f[0], f[1], f[2]);
  return t;
}
Mesh from_o3d(const open3d::geometry::TriangleMesh& t) {
  Mesh m;
  for (const auto& p : t.vertices_) m.points.push_back({p.x(), p.y(), p.z()});
  for (const auto& f : t.triangles_)
    if (f[0] != f[1] && f[1] != f[2] && f[0] != f[2]) m.faces.push_back({f[0], f[1], f[2]});
  return m;
}

using K = CGAL::Simple_cartesian<double>;
using SM = CGAL::Surface_mesh<K::Point_3>;

Mesh isotropic_remesh(const Mesh& m, double edge) {
  SM sm;
  std::vector<SM::Vertex_index> v;
  for (const Vec3& p : m.points) v.push_back(sm.add_vertex(K::Point_3(p.x, p.y, p.z)));
  for (const Tri& f : m.faces) sm.add_face(v[f[0]], v[f[1]], v[f[2]]);
  CGAL::Polygon_mesh_processing::isotropic_remeshing(faces(sm), edge, sm,
                                                     CGAL::parameters::number_of_iterations(3));
  sm.collect_garbage();
  Mesh out;
  for (auto vi : sm.vertices()) {
    const auto& p = sm.point(vi);
    out.points.push_back({p.x(), p.y(), p.z()});
  }
  for (auto fi : sm.faces()) {
    Tri t;
    int k = 0;
    for (auto vi : vertices_around_face(sm.halfedge(fi), sm)) t[k++] = static_cast<int>(vi.idx());
    out.faces.push_back(t);
  }
  return out;
}

Mesh butterfly(const Mesh& m) {
  OMesh om = to_openmesh(m);
  OpenMesh::Subdivider::Uniform::ModifiedButterflyT<OMesh> sub;
  sub.attach(om);
  sub(1);
  sub.detach();
  Mesh out;
  from_openmesh(om, out);
  return out;
}

// Keeps the faces on one side of a random plane so that about `keep` of them remain.
Mesh plane_crop(const Mesh& m, double keep, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Vec3 n{g(rng), g(rng), g(rng)};
  n = n / norm(n);
  std::vector<double> h;
  for (const Tri& f : m.faces) h.push_back(dot(n, m.points[f[0]] + m.points[f[1]] + m.points[f[2]]));
  std::vector<double> s = h;
  std::nth_element(s.begin(), s.begin() + static_cast<long>(keep * (s.size() - 1)), s.end());
  const double cut = s[static_cast<long>(keep * (s.size() - 1))];
  Mesh out;
  std::vector<int> map(m.points.size(), -1);
  for (size_t i = 0; i < m.faces.size(); ++i) {
    if (h[i] > cut) continue;
    Tri t;
    for (int k = 0; k < 3; ++k) {
      int& q = map[m.faces[i][k]];
      if (q < 0) q = static_cast<int>(out.points.size()), out.points.push_back(m.points[m.faces[i][k]]);
      t[k] = q;
    }
    out.faces.push_back(t);
  }
  return out;
}

// Similarity, reordering and a 7-digit file, as the suspect would arrive.
Mesh as_received(const Mesh& m, unsigned seed) {
  AttackOptions o;
  o.seed = seed;
  o.reorder = true;
  o.similarity = true;
  Mesh s = apply_attacks(m, o).mesh;
  const std::string path = (std::filesystem::temp_directory_path() / ("hwm_stress_" + std::to_string(seed) + ".off")).string();
  WriteOptions wo;
  wo.precision = 7;
  write_mesh(s, path, wo);
  ReadOptions ro;
  ro.validate = false;
  Mesh back = read_mesh(path, ro);
  std::filesystem::remove(path);
  return back;
}

}  // namespace

int false_claims(int tries, const std::string& path, int max_levels) {
  const Mesh m = read_mesh(path);
  const Bits payload = bits_from_hex("c0ffee0123456789");
  WatermarkParams p;
  p.max_levels = max_levels;
  const Hierarchy h0 = analyze(m, analysis_options(p));
  int intact = 0;
  double sum = 0, sum2 = 0, worst = 0;
  for (int k = 0; k < tries; ++k) {
    const Keys keys = Keys::from_passphrase("false claim " + std::to_string(k));
    Hierarchy h = h0;
    EmbedRequest req;
    req.robust = payload;
    embed_watermarks(h, req, keys, p);
    Mesh w = m;
    w.points = h.levels[0].points;
    // The original is already in the reference's pose: resampling alone (the registration would find the
    // identity), then the informed reading with the right key.
    const Hierarchy hw = analyze(w, analysis_options(p));
    const Resampling r = resample_at_reference(m, w, 0.01 * bounding_box(w.points).diagonal());
    const RobustExtraction x = extract_robust_informed(hw, r.points, r.erased, 64, keys, p.robust, payload);
    intact += x.intact;
    const double c = x.correlation.value_or(0);
    sum += c, sum2 += c * c, worst = std::max(worst, c);
  }
  const double mean = sum / tries, sd = std::sqrt(std::max(0.0, sum2 / tries - mean * mean));
  std::printf("%s: %d tries, %d intact, correlation mean %.4f, sd %.4f, max %.3f\n", path.c_str(), tries, intact, mean, sd, worst);
  return 0;
}

int main(int argc, char** argv) {
  if (argc >= 4 && std::string(argv[1]) == "--false-claims")
    return false_claims(std::atoi(argv[2]), argv[3], argc >= 6 && std::string(argv[4]) == "--max-levels" ? std::atoi(argv[5]) : -1);
  if (argc < 3) {
    std::fprintf(stderr, "usage: hwm_informed_stress KEY MESH... [--original]\n");
    return 2;
  }
  bool original_reference = false;
  std::vector<std::string> meshes;
  for (int i = 2; i < argc; ++i)
    if (std::string(argv[i]) == "--original") original_reference = true;
    else meshes.push_back(argv[i]);
  const Keys keys = Keys::from_passphrase(argv[1]);
  const Bits payload = bits_from_hex("c0ffee0123456789");
  std::printf("| mesh | attack | suspect V | correlation | intact | erased edges | RMS residual | overlap | time (s) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (const std::string& path : meshes) {
    const Mesh m = read_mesh(path);
    WatermarkParams p;
    Hierarchy h = analyze(m, analysis_options(p));
    EmbedRequest req;
    req.robust = payload;
    embed_watermarks(h, req, keys, p);
    Mesh w = m;
    w.points = h.levels[0].points;
    const Mesh& ref = original_reference ? m : w;
    const Hierarchy href = analyze(ref, analysis_options(p));
    const double diag = bounding_box(w.points).diagonal();
    const int nf = w.num_faces();
    struct Attack {
      std::string name;
      std::function<Mesh()> run;
    };
    std::vector<Attack> attacks = {
        {"none", [&] { return w; }},
        {"Open3D quadric 50%", [&] { return from_o3d(*to_o3d(w).SimplifyQuadricDecimation(nf / 2, 1e30, 1.0)); }},
        {"Open3D quadric 10%", [&] { return from_o3d(*to_o3d(w).SimplifyQuadricDecimation(nf / 10, 1e30, 1.0)); }},
        {"Open3D vertex clustering 1%", [&] { return from_o3d(*to_o3d(w).SimplifyVertexClustering(0.01 * diag)); }},
        {"CGAL isotropic remeshing 1%", [&] { return isotropic_remesh(w, 0.01 * diag); }},
        {"Open3D Loop x1", [&] { return from_o3d(*to_o3d(w).SubdivideLoop(1)); }},
        {"OpenMesh butterfly x1", [&] { return butterfly(w); }},
        {"plane crop 90%", [&] { return plane_crop(w, 0.9, 7); }},
        {"plane crop 50%", [&] { return plane_crop(w, 0.5, 8); }},
        {"chain: quadric 50% + noise 0.1% + crop 70%", [&] {
           Mesh d = from_o3d(*to_o3d(w).SimplifyQuadricDecimation(nf / 2, 1e30, 1.0));
           add_noise(d, 0.001, NoiseKind::kUniform, 11);
           return plane_crop(d, 0.7, 9);
         }},
        {"unwatermarked original (false claim?)", [&] { return m; }},
    };
    unsigned seed = 100;
    for (const Attack& a : attacks) {
      const Mesh s = as_received(a.run(), ++seed);
      const auto t0 = std::chrono::steady_clock::now();
      const InformedExtraction x = extract_informed(s, ref, href, keys, p, 64, payload);
      const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const std::string name = std::filesystem::path(path).stem().string();
      if (!x.robust) {
        std::printf("| %s | %s | %d | - | %s | - | %.2e | %.3f | %.2f |\n", name.c_str(), a.name.c_str(),
                    s.num_vertices(), x.matched ? x.robust_error.c_str() : x.mismatch.c_str(),
                    x.registration.rms_residual, x.registration.overlap, sec);
        continue;
      }
      std::printf("| %s | %s | %d | %.3f | %s | %d of %d | %.2e | %.3f | %.2f |\n", name.c_str(), a.name.c_str(),
                  s.num_vertices(), x.robust->correlation.value_or(0), x.robust->intact ? "yes" : "no",
                  x.robust->erased_edges, x.robust->edges_used, x.registration.rms_residual, x.registration.overlap, sec);
      std::fflush(stdout);
    }
  }
  return 0;
}
