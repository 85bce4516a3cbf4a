// Additive noise (Section VII-B): uniform or Gaussian per coordinate, relative to the mean distance from
// the vertices to their centroid. Gaussian deviates by Box-Muller from the seeded ChaCha20 stream.
#include <cmath>
#include <numbers>

#include "attacks/attacks.h"
#include "core/mesh_stats.h"
#include "keys/keys.h"

namespace hwm {

void add_noise(Mesh& mesh, double amplitude, NoiseKind kind, std::uint64_t seed, const std::vector<std::uint8_t>* mask) {
  const double a = amplitude * mean_distance_to_center(mesh.points);
  KeyedStream s(seed_key(seed), kind == NoiseKind::kUniform ? 4 : kind == NoiseKind::kGaussian ? 5 : 6);
  auto gaussian = [&s]() {
    const double u1 = 1.0 - s.next_double();  // (0, 1]
    const double u2 = s.next_double();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
  };
  // Every vertex draws its three numbers whether masked or not, so a region does not shift the stream.
  for (size_t i = 0; i < mesh.points.size(); ++i) {
    Vec3 n;
    for (int k = 0; k < 3; ++k)
      n[k] = kind == NoiseKind::kUniform ? s.uniform(-a, a) : kind == NoiseKind::kGaussian ? a * gaussian() : (s.bit() ? a : -a);
    if (!mask || (*mask)[i]) mesh.points[i] += n;
  }
}

}  // namespace hwm
