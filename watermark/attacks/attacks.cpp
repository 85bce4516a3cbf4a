#include "attacks/attacks.h"

#include "informed/registration.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "attacks/subdivision.h"
#include "core/error.h"
#include "core/digits.h"
#include "keys/keys.h"

namespace hwm {

std::vector<std::uint8_t> region_mask(const Mesh& mesh, const Region& region) {
  std::vector<std::uint8_t> mask(mesh.points.size(), 0);
  for (int v : region.vertices) {
    if (v < 0 || v >= mesh.num_vertices())
      throw ParameterError("region vertex " + std::to_string(v) + " is out of range (the mesh has " +
                           std::to_string(mesh.num_vertices()) + " vertices)");
    mask[v] = 1;
  }
  if (region.center >= 0 || region.radius > 0) {
    if (region.center < 0 || region.center >= mesh.num_vertices())
      throw ParameterError("--center " + std::to_string(region.center) + " is out of range (the mesh has " +
                           std::to_string(mesh.num_vertices()) + " vertices)");
    if (!(region.radius > 0)) throw ParameterError("--radius must be positive");
    const Vec3 c = mesh.points[region.center];
    const double r2 = region.radius * region.radius;
    for (size_t i = 0; i < mesh.points.size(); ++i)
      if (norm2(mesh.points[i] - c) <= r2) mask[i] = 1;
  }
  return mask;
}

Similarity random_similarity(std::uint64_t seed, double diagonal) {
  KeyedStream s(seed_key(seed), 2);
  // Shoemake's uniform random unit quaternion.
  const double u1 = s.next_double(), u2 = s.next_double(), u3 = s.next_double();
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  const double two_pi = 2 * std::numbers::pi;
  double qx = a * std::sin(two_pi * u2), qy = a * std::cos(two_pi * u2);
  double qz = b * std::sin(two_pi * u3), qw = b * std::cos(two_pi * u3);
  if (qw < 0) qx = -qx, qy = -qy, qz = -qz, qw = -qw;
  Similarity sim;
  const double sn = std::sqrt(qx * qx + qy * qy + qz * qz);
  sim.angle_deg = 2 * std::atan2(sn, qw) * 180 / std::numbers::pi;
  sim.axis = sn > 0 ? Vec3{qx / sn, qy / sn, qz / sn} : Vec3{0, 0, 1};
  sim.translation = Vec3{s.uniform(-1, 1), s.uniform(-1, 1), s.uniform(-1, 1)} * (diagonal / std::sqrt(3.0));
  sim.scale = std::exp2(s.uniform(-1, 1));
  return sim;
}

void apply_similarity(Mesh& mesh, const Similarity& sim) {
  const Vec3 k = normalized(sim.axis);
  if (norm2(k) == 0) throw ParameterError("the rotation axis must not be zero");
  if (!(sim.scale > 0) || !std::isfinite(sim.scale)) throw ParameterError("the similarity scale must be positive");
  const double t = sim.angle_deg * std::numbers::pi / 180;
  const double c = std::cos(t), s = std::sin(t);
  for (Vec3& p : mesh.points) p = rotate_about(p, k, c, s) * sim.scale + sim.translation;
}

void undo_similarity(Mesh& mesh, const Similarity& sim) {
  const Vec3 k = normalized(sim.axis);
  if (norm2(k) == 0) throw ParameterError("the rotation axis must not be zero");
  const double t = -sim.angle_deg * std::numbers::pi / 180;
  const double c = std::cos(t), s = std::sin(t);
  for (Vec3& p : mesh.points) p = rotate_about((p - sim.translation) / sim.scale, k, c, s);
}

Mesh aligned_to_input(const AttackResult& r) {
  Mesh m = r.mesh;
  if (r.similarity) undo_similarity(m, *r.similarity);
  return m;
}

void reorder(Mesh& mesh, std::uint64_t seed, std::vector<int>* source) {
  const Key32 key = seed_key(seed);
  const int nv = mesh.num_vertices(), nf = mesh.num_faces();
  const std::vector<int> vperm = keyed_permutation(key, nv, 0);  // output vertex i is input vperm[i]
  const std::vector<int> fperm = keyed_permutation(key, nf, 1);
  std::vector<int> new_index(nv);
  for (int i = 0; i < nv; ++i) new_index[vperm[i]] = i;
  Mesh out;
  out.points.resize(nv);
  for (int i = 0; i < nv; ++i) out.points[i] = mesh.points[vperm[i]];
  if (!mesh.colors.empty()) {
    out.colors.resize(nv);
    for (int i = 0; i < nv; ++i) out.colors[i] = mesh.colors[vperm[i]];
  }
  KeyedStream rot(key, 3);
  out.faces.resize(nf);
  for (int f = 0; f < nf; ++f) {
    const Tri& t = mesh.faces[fperm[f]];
    const int r = static_cast<int>(rot.below(3));
    out.faces[f] = {new_index[t[r]], new_index[t[(r + 1) % 3]], new_index[t[(r + 2) % 3]]};
  }
  if (source) {
    std::vector<int> composed(nv);
    for (int i = 0; i < nv; ++i) composed[i] = source->empty() ? vperm[i] : (*source)[vperm[i]];
    *source = std::move(composed);
  }
  mesh = std::move(out);
}

// Any value given counts, a negative one too: apply_attacks then refuses it by name, where "no attack given"
// would hide the mistake.
bool AttackOptions::any() const {
  return reorder || similarity || similarity_given || noise != 0 || smooth != 0 || quantize != 0 || local_noise != 0 ||
         local_pull != 0 || local_rotate != 0 || crop != 0 || simplify != 0 || cluster != 0 || quadric != 0 ||
         !subdivide.empty() || precision != 0;
}

namespace {
std::string g(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}
}  // namespace

std::string AttackOptions::describe() const {
  std::ostringstream o;
  auto add = [&](const std::string& s) { o << (o.tellp() > 0 ? " + " : "") << s; };
  if (reorder) add("reorder");
  if (similarity || similarity_given) add("similarity");
  const std::string kind = noise_kind == NoiseKind::kGaussian ? "gaussian " : noise_kind == NoiseKind::kBinary ? "binary " : "";
  if (noise > 0) add(kind + "noise " + g(noise * 100) + "%");
  if (smooth > 0) add("smooth " + std::to_string(smooth) + " (lambda " + g(lambda) + ")");
  if (quantize > 0) add("quantize " + std::to_string(quantize) + " bits (" + (quantize_mode == QuantizeMode::kCenter ? "center" : "bbox") + ")");
  if (local_noise > 0) add("local " + kind + "noise " + g(local_noise * 100) + "%");
  if (local_pull != 0) add("local pull " + g(local_pull));
  if (local_rotate != 0) add("local rotate " + g(local_rotate) + " deg");
  if (crop > 0) add("crop " + g(crop));
  if (simplify > 0) add("simplify " + g(simplify));
  if (cluster > 0) add("Open3D vertex clustering " + g(cluster * 100) + "%");
  if (quadric > 0) add("Open3D quadric decimation " + g(quadric));
  if (!subdivide.empty()) add("subdivide " + subdivide);
  if (precision > 0) add("precision " + std::to_string(precision) + " digits");
  return o.tellp() > 0 ? o.str() : "none";
}

AttackResult apply_attacks(const Mesh& input, const AttackOptions& o, Progress& progress) {
  if (o.noise < 0 || o.local_noise < 0) throw ParameterError("--noise and --local-noise must not be negative");
  if (o.smooth < 0) throw ParameterError("--smooth must not be negative");
  if (o.quantize < 0 || o.quantize > 30) throw ParameterError("--quantize takes 1 to 30 bits");
  if (o.crop < 0 || o.crop >= 1) throw ParameterError("--crop takes a fraction in (0, 1)");
  if (o.simplify < 0 || o.simplify >= 1) throw ParameterError("--simplify takes a target vertex ratio in (0, 1)");
  if (o.cluster < 0 || o.cluster >= 0.5) throw ParameterError("--cluster takes a cell size in (0, 0.5) of the diagonal");
  if (o.quadric < 0 || o.quadric >= 1) throw ParameterError("--quadric takes a target face ratio in (0, 1)");
  if (!o.subdivide.empty() && o.subdivide != "midpoint" && o.subdivide != "loop")
    throw ParameterError("--subdivide takes midpoint or loop, not '" + o.subdivide + "'");
  if (o.precision < 0 || o.precision > 17) throw ParameterError("--precision takes 1 to 17 digits");
  const bool local = o.local_noise > 0 || o.local_pull != 0 || o.local_rotate != 0;
  if (local && o.region.center < 0 && o.region.vertices.empty())
    throw ParameterError("local attacks need a region: --center VERTEX --radius R");

  AttackResult r;
  r.mesh = input;
  r.source.resize(input.points.size());
  for (size_t i = 0; i < r.source.size(); ++i) r.source[i] = static_cast<int>(i);
  // The region is chosen on the input, so that --center names a vertex of the file the user looked at.
  std::vector<std::uint8_t> mask;
  if (local) mask = region_mask(input, o.region);

  if (o.reorder) reorder(r.mesh, o.seed, &r.source);
  if (o.similarity_given) r.similarity = *o.similarity_given;
  else if (o.similarity) r.similarity = random_similarity(o.seed, bounding_box(r.mesh.points).diagonal());
  if (r.similarity) apply_similarity(r.mesh, *r.similarity);
  if (o.noise > 0) add_noise(r.mesh, o.noise, o.noise_kind, o.seed);
  progress.update(0.1);
  if (o.smooth > 0) laplacian_smooth(r.mesh, o.smooth, o.lambda, progress);
  if (o.quantize > 0) quantize(r.mesh, o.quantize, o.quantize_mode);
  if (local) {
    // Re-express the region in the current vertex order.
    std::vector<std::uint8_t> cur(r.mesh.points.size());
    for (size_t i = 0; i < cur.size(); ++i) cur[i] = mask[r.source[i]];
    Region reg;
    for (size_t i = 0; i < cur.size(); ++i)
      if (cur[i]) reg.vertices.push_back(static_cast<int>(i));
    if (o.region.center >= 0)
      for (size_t i = 0; i < cur.size(); ++i)
        if (r.source[i] == o.region.center) reg.center = static_cast<int>(i);
    reg.radius = o.region.radius;
    if (reg.center < 0 && !reg.vertices.empty()) reg.center = reg.vertices.front();
    if (o.local_noise > 0) add_noise(r.mesh, o.local_noise, o.noise_kind, o.seed ^ 0x6c6f63616cULL, &cur);
    if (o.local_pull != 0) local_pull(r.mesh, reg, o.local_pull);
    if (o.local_rotate != 0) local_rotate(r.mesh, reg, o.local_rotate);
  }
  progress.update(0.5);
  if (o.crop > 0) {
    crop(r.mesh, o.crop, &r.source);
    r.connectivity_changed = true;
  }
  if (o.simplify > 0) {
    simplify(r.mesh, o.simplify, progress);
    r.source.assign(r.mesh.points.size(), -1);
    r.connectivity_changed = true;
  }
  if (o.cluster > 0) {
    r.mesh = open3d_vertex_clustering(r.mesh, o.cluster * bounding_box(r.mesh.points).diagonal());
    r.source.assign(r.mesh.points.size(), -1);
    r.connectivity_changed = true;
  }
  if (o.quadric > 0) {
    r.mesh = open3d_quadric_decimation(r.mesh, std::max(1, static_cast<int>(std::lround(o.quadric * r.mesh.num_faces()))));
    r.source.assign(r.mesh.points.size(), -1);
    r.connectivity_changed = true;
  }
  if (!o.subdivide.empty()) {
    r.mesh = subdivide(r.mesh, o.subdivide == "loop" ? SubdivisionScheme::kLoop : SubdivisionScheme::kMidpoint);
    r.source.resize(r.mesh.points.size(), -1);
    r.connectivity_changed = true;
  }
  if (o.precision > 0)
    for (Vec3& p : r.mesh.points) p = round_to_digits(p, o.precision);
  if (local) {
    r.region.assign(r.mesh.points.size(), 0);
    for (size_t i = 0; i < r.region.size(); ++i) r.region[i] = r.source[i] >= 0 ? mask[r.source[i]] : 0;
  }
  progress.update(1.0);
  return r;
}

}  // namespace hwm
