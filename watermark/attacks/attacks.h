// The attacks of Section VII (robustness, Tables IV-VI; fragile localisation, Fig. 12) and the
// connectivity attacks of Section IV-D, as one options struct applied in a fixed, documented order so
// that the command line (`hwm attack`), --batch jobs, the evaluation grid and the viewer's attack panel
// run exactly the same code. Every random attack draws from the ChaCha20 stream of seed_key(seed).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/laplacian.h"
#include "core/mesh.h"
#include "core/progress.h"

namespace hwm {

// A region for local attacks: the vertices within `radius` (mesh units, Euclidean) of vertex `center`,
// or an explicit vertex set.
struct Region {
  int center = -1;
  double radius = 0;
  std::vector<int> vertices;
};
// Per-vertex mask of the region (1 inside). Throws ParameterError when the centre is out of range.
std::vector<std::uint8_t> region_mask(const Mesh& mesh, const Region& region);

struct Similarity {
  Vec3 axis{0, 0, 1};
  double angle_deg = 0;
  Vec3 translation{};
  double scale = 1;
};
// A random rotation (uniform on SO(3)), translation up to one bounding-box diagonal and scale in [0.5, 2].
Similarity random_similarity(std::uint64_t seed, double diagonal);
void apply_similarity(Mesh& mesh, const Similarity& s);

// Random vertex and face permutation and a random rotation of each face's index cycle (orientation kept).
// `source` receives, per output vertex, its input index.
void reorder(Mesh& mesh, std::uint64_t seed, std::vector<int>* source = nullptr);

enum class NoiseKind { kUniform, kGaussian, kBinary };
// Additive noise per coordinate: uniform in [-A d, A d], Gaussian with sigma A d, or binary (+-A d, the
// "binary invisible noise" of Fig. 12(b)), d the mean distance from the vertices to their centroid (Section VII-B). With a mask, only masked vertices move.
void add_noise(Mesh& mesh, double amplitude, NoiseKind kind, std::uint64_t seed,
               const std::vector<std::uint8_t>* mask = nullptr);
// d: mean_distance_to_center (core/mesh_stats.h).

// laplacian_smooth and its inverse (the robust extractor's smoothing hypotheses) are in core/laplacian.h.

enum class QuantizeMode { kCenter, kBBox };
// kCenter (the paper, Section VII-B): the distance of each vertex to the centroid is quantised to one of 2^b
// levels spanning [min, max] distance; the vertex moves along its direction from the centroid.
// kBBox (Wang et al., SMI 2010 benchmark): each coordinate is rounded to a grid of 2^b levels spanning the
// bounding box on that axis.
void quantize(Mesh& mesh, int bits, QuantizeMode mode);

// Local attacks (Fig. 12 (b)-(d)). Pull: the masked vertices move by D * w(d) along the centre's vertex
// normal, w(d) = (1 - (d/R)^2)^2 a smooth falloff. Rotate: the masked vertices turn rigidly by `deg`
// around an axis through the centre in its tangent plane (a nod, as the head of Fig. 12(d)).
void local_pull(Mesh& mesh, const Region& region, double distance);
void local_rotate(Mesh& mesh, const Region& region, double degrees);

// Cropping: removes the faces whose centroid lies in the last `fraction` of the bounding box along its
// longest axis, then the vertices no face uses. `source` as for reorder().
void crop(Mesh& mesh, double fraction, std::vector<int>* source = nullptr);

// Quadric-error simplification (OpenMesh decimater, topology kept) to about ratio x V vertices.
void simplify(Mesh& mesh, double ratio, Progress& progress = null_progress());
Mesh decimate_to(const Mesh& mesh, int target_vertices, Progress& progress = null_progress());

// Every attack, applied in this order: reorder, similarity, noise, smoothing, quantisation, local noise,
// local pull, local rotation, crop, simplification, subdivision, storage precision.
struct AttackOptions {
  std::uint64_t seed = 1;
  bool reorder = false;
  bool similarity = false;
  std::optional<Similarity> similarity_given;  // used instead of a random one when set
  double noise = 0;                           // A, fraction of the mean vertex-to-centre distance
  NoiseKind noise_kind = NoiseKind::kUniform;
  int smooth = 0;
  double lambda = 0.10;
  int quantize = 0;                           // bits
  QuantizeMode quantize_mode = QuantizeMode::kCenter;
  double local_noise = 0, local_pull = 0, local_rotate = 0;
  Region region;
  double crop = 0;
  double simplify = 0;                        // target vertex ratio in (0, 1)
  // Another tool's operators (Open3D, through the informed extraction's run-time module): vertex clustering
  // with cells of this fraction of the bounding-box diagonal, quadric decimation to this ratio of the faces.
  // Clustering may leave a non-manifold mesh, which only the informed extraction reads.
  double cluster = 0;
  double quadric = 0;
  std::string subdivide;                      // "", "midpoint" or "loop"
  int precision = 0;                          // significant digits
  bool any() const;
  std::string describe() const;               // "noise 0.25% + smooth 10 (lambda 0.1)"
};

struct AttackResult {
  Mesh mesh;
  // Per output vertex: its input vertex (-1 for vertices the attack created).
  std::vector<int> source;
  // Per output vertex: 1 when a local attack's region contains it.
  std::vector<std::uint8_t> region;
  bool connectivity_changed = false;
  // The similarity the attack applied (random or given), so that distances can be measured after undoing it.
  std::optional<Similarity> similarity;
};

// The mesh in the pose it had before `s`: p -> R^-1 ((p - t) / scale).
void undo_similarity(Mesh& mesh, const Similarity& s);
// The attacked mesh in the input's pose (its similarity undone, if any): what distances are measured on, since
// a distance across a known pose change measures the pose, not the attack.
Mesh aligned_to_input(const AttackResult& r);

// Throws ParameterError for out-of-range parameters, naming the flag.
AttackResult apply_attacks(const Mesh& mesh, const AttackOptions& o, Progress& progress = null_progress());

}  // namespace hwm
