// The remesher's repair passes (remesh/remesher.cpp), each through the surface mover so that no move folds a
// triangle or leaves an angle below the floor at any level: the greedy fold repair, the angle raising, the
// untangling, the coverage of protrusions, and the report's test of flipped triangles against the input.
#pragma once

#include <vector>

#include "core/mesh.h"
#include "metrics/closest_point.h"
#include "remesh/surface_mover.h"

namespace hwm::remesh_detail {

// Greedy repair of the folds that relaxation leaves: each vertex of a folded triangle tries a few moves
// along the surface (towards its neighbours' mean by a quarter, a half and all the way, and half way to
// each neighbour) and keeps the one that leaves the fewest folded triangles around it, if that is fewer
// than now. Returns the folded triangles left.
int repair_folds(SurfaceMover& mover, Mesh& m, int rounds);

// Triangles whose smallest angle is below the floor: each corner of one tries a few moves along the surface
// (towards its neighbours' mean by a quarter, a half and all the way; away from the opposite edge's line by
// a half and all of its distance to it; away from either other corner, for a needle) and keeps the one that leaves the largest smallest angle around it,
// if larger than now (the mover never lets a move fold a triangle). Returns the triangles left below it.
int improve_angles(SurfaceMover& mover, Mesh& m, double floor_deg, int rounds);

// Local relaxation where the map folds: where it stretches strongly, three neighbouring vertices can land
// on the input in the wrong turning order. Each round moves the vertices of the folded triangles and of
// their one-rings to their neighbours' mean along the surface. Returns the folded triangles left.
int untangle(SurfaceMover& mover, Mesh& m, int rounds, double step);

// Coverage: where the map from the base compresses a protrusion, no remesh vertex may land on it. Each input
// sample (`normals` its surface normal) is owned by the closest remesh triangle that faces its normal; every
// vertex moves towards the centroid of the uncovered samples it owns, by `weight`, for `rounds` rounds.
void cover_protrusions(SurfaceMover& mover, Mesh& m, const std::vector<Vec3>& samples, const std::vector<Vec3>& normals,
                       int rounds, double weight);

// Faces whose normal opposes the normal of the input face nearest to their centroid.
std::vector<int> flipped_faces(const Mesh& m, const Mesh& reference, const TriangleBvh& ref);

}  // namespace hwm::remesh_detail
