// Synchronisation and local geometry shared by the schemes: the descending-length ordering of a level's
// edges (Sections IV-B and V-A) with deterministic, geometric tie-breaking; the traversal order of a level's
// edges from a seed edge and its canonical direction (the robust mark's topology synchronisation,
// docs/robust_sync.md), with a cache of traversals; and a canonical direction for WCVs whose norm is zero.
#pragma once

#include <map>
#include <mutex>
#include <tuple>
#include <vector>

#include "wavelet/lazy_wavelet.h"

namespace hwm {

// Edges of level j sorted by descending length. Exact ties are broken by the summed perimeter of the
// incident faces (descending), then by the lexicographic order of the endpoint coordinates, never by
// element indices.
std::vector<int> edges_by_length(const Hierarchy& h, int level);

// Edges of level j in the order of a breadth-first traversal of its faces that starts in the face on the
// left of the seed half-edge (edge `seed`, from its first endpoint to its second, or the other way round when
// `reversed`), visits each face's edges from the entry half-edge in the face orientation, and the neighbours
// across them in that order (issue "topology sync"). Noise, smoothing, quantisation and similarity
// transforms cannot change it; element order does not enter. Edges of other components follow by length.
std::vector<int> edges_by_traversal(const Hierarchy& h, int level, int seed, bool reversed);
// The geometric orientation of a seed edge used at embedding: from the endpoint whose incident edges are
// longer in total (ties: lexicographically larger point) to the other; returns whether that is reversed.
bool canonical_seed_reversed(const Hierarchy& h, int level, int seed);

// edges_by_traversal's orders, each computed once: they depend on the connectivity only, so the
// synchronisation hypotheses of every geometry and payload length of one extraction (meshes of the same
// connectivity) share them. Safe to use from several threads.
class TraversalCache {
 public:
  const std::vector<int>& get(const Hierarchy& h, int level, int seed, bool reversed);

 private:
  std::mutex mutex_;
  std::map<std::tuple<int, int, bool>, std::vector<int>> orders_;
};

// Unit vector for a WCV of edge e of level j when its own direction is undefined: the mean normal of the
// incident faces projected off the edge, or any unit vector perpendicular to the edge.
Vec3 canonical_direction(const Hierarchy& h, int level, int e);

}  // namespace hwm
