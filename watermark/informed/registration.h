// Alignment of a suspect mesh to the owner's reference and resampling of its surface at the reference's
// vertices, for the informed extraction (docs/informed.md). Both run on Open3D (its FPFH features, RANSAC
// global registration, ICP and Embree ray casting), whose headers stay inside registration.cpp, which is
// built as a run-time module loaded on the first call (registration_module.h).
//
// Registration, with no manual help: both meshes are put in a frame of their own (area-weighted centroid and
// RMS radius, so that the scale estimate does not depend on how densely either is sampled); FPFH features of
// voxel-downsampled surface samples are matched by RANSAC for a few scale corrections (cropping makes the
// suspect's radius smaller than the shape's); the promising candidates are refined by ICP, point to point
// with the scale, then point to plane with a Tukey kernel, and the one that puts most of the suspect on the
// reference surface wins. The reference's rotational symmetries are then found, the winner's turns about each
// symmetry axis screened, and the poses nearly as good kept as alternatives for the mark to decide. A surface
// of revolution (a continuous symmetry) has its axis fitted instead, the suspect's own axis put on it and the
// pose's scale searched along it; its angle is left to the mark (informed.h: the turns screened).
// Open3D's random stream is seeded and the whole registration runs on one OpenMP thread (the RANSAC's threads
// share the stream, the other stages' parallel sums add in a scheduling-dependent order), so a run repeats
// itself at any load and on any machine. Resampled hits are lifted onto
// the suspect's Phong tessellation (resample_at_reference). The same module gives the attacks Open3D's vertex
// clustering and quadric decimation (another tool's operators).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/progress.h"

namespace hwm {

// x_reference = scale * rotation * x_suspect + translation.
struct Similarity3 {
  double scale = 1;
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};  // row-major
  Vec3 translation{};
  Vec3 apply(const Vec3& p) const {
    const auto& r = rotation;
    return Vec3{r[0] * p.x + r[1] * p.y + r[2] * p.z, r[3] * p.x + r[4] * p.y + r[5] * p.z,
                r[6] * p.x + r[7] * p.y + r[8] * p.z} * scale + translation;
  }
};

struct RegistrationOptions {
  // Symmetric shapes: rotations about the reference's principal axes through its centroid, in
  // steps of 360 / `symmetry_scan_steps` degrees, that map its samples within `symmetry_residual` (RMS, fraction
  // of the diagonal; twice the winner's residual where that is more) of its own surface are the shape's
  // symmetries. The winning pose composed with each is
  // screened, with every other turn about the same axes, by a coarse ICP; those within max(best,
  // `pose_tolerance`) of the best screened residual are refined in full (at most `max_refined_images`), and every refined pose whose RMS residual is within
  // max(best, `pose_tolerance`) of the best one's is kept as an alternative for the mark to decide
  // (Registration::alternatives).
  // A principal axis about which every scanned turn stays within the symmetry residual is fitted and kept as
  // a continuous symmetry when, about the fitted axis, every turn stays within `continuous_residual` (RMS,
  // fraction of the diagonal) of the reference's own surface; its turns are screened as a discrete
  // symmetry's, but no alternatives are kept (the informed reading searches the angle by the mark).
  bool symmetry = true;
  double continuous_residual = 1e-3;
  int symmetry_steps = 72;       // the turns screened about a symmetry axis found
  int symmetry_scan_steps = 24;  // the rotations tried to find the symmetries (15 degrees)
  double symmetry_residual = 0.005;
  double pose_tolerance = 2e-4;
  int max_alternatives = 8;
  int max_refined_images = 3;  // images refined in full, the best screened first
  // Only a winner that matches (InformedOptions' defaults: RMS residual at most 1% of the diagonal, overlap at
  // least 50%) has its symmetric images tried.
  double symmetry_max_residual = 0.01;
  double symmetry_min_overlap = 0.5;
  // Scale corrections tried on top of the radius ratio, in order. A correction whose global stage matches
  // at least 60% of the suspect's samples is refined at once, and the search stops when the refined
  // alignment puts at least `good_overlap` of the suspect's vertices on the reference; otherwise every
  // correction's global stage runs and the two best are refined.
  std::vector<double> scale_corrections{1.0, 0.85, 0.72, 0.6, 0.5, 1.18};
  double good_overlap = 0.9;
  // Voxel size of the global stage, as a fraction of the reference's bounding-box diagonal.
  double voxel = 1.0 / 50;
  // A suspect point counts as on the reference surface within this distance (fraction of the diagonal).
  double inlier_distance = 0.005;
  int ransac_iterations = 30000;
  int seed = 1;
  // Refine this pose only (the fine stage of the registration from it: no global stage, no symmetry search);
  // the informed reading of a surface of revolution refines each turn it reads against a watermarked reference,
  // whose mark lets the fine stage lock on once the turn is right.
  std::optional<Similarity3> start;
};

// A rotation about the reference's centroid that maps it nearly onto itself, or a continuous symmetry.
struct Symmetry {
  Vec3 axis;               // a principal axis of the reference's surface (unit)
  double angle_deg = 0;
  double rms_residual = 0;  // of the reference's samples so rotated, against its surface / diagonal
  // A surface of revolution: every turn about `axis` through `center` maps the reference onto itself within
  // the symmetry residual, so the geometry cannot tell the angle and only the mark can (informed.h). The axis
  // is then fitted (a self-registration of the reference turned by 90 degrees), `angle_deg` is 0 and
  // `rms_residual` the largest over the turns tried. For a discrete symmetry, `center` is the centroid.
  bool continuous = false;
  Vec3 center;
};

// One refined pose and how well it puts the suspect on the reference.
struct Pose {
  Similarity3 transform;
  double rms_residual = 0, overlap = 0;
};

struct Registration {
  Similarity3 transform;       // suspect -> reference
  double rms_residual = 0;     // RMS distance of the aligned suspect's vertices to the reference surface / diagonal
  double overlap = 0;          // fraction of the suspect's vertices within inlier_distance of the reference
  double scale_correction = 1;  // the winning correction
  int candidates = 0;          // scale corrections tried
  double diagonal = 0;         // the reference's bounding-box diagonal (the unit of the residuals)
  std::vector<Symmetry> symmetries;  // found on the reference (RegistrationOptions::symmetry)
  // Other refined poses nearly as good as `transform` (a symmetric shape's images), best first: the informed
  // reading tries each after `transform`, every one counted in the false-positive bound.
  std::vector<Pose> alternatives;
  int poses_refined = 0;       // ICP runs, the symmetric images included
};

// Throws MeshError when either mesh has no triangle with area.
Registration register_to_reference(const Mesh& suspect, const Mesh& reference, const RegistrationOptions& o = {},
                                   Progress& progress = null_progress());

struct Resampling {
  std::vector<Vec3> points;           // per reference vertex: the suspect surface there (the reference point when erased)
  std::vector<std::uint8_t> erased;   // 1: no suspect surface near this vertex (cropped away, a hole)
  std::vector<double> distance;       // how far the reference vertex moved to reach the suspect surface (NaN when erased)
  int by_ray = 0, by_closest = 0, erased_count = 0;
};

// For each vertex of `reference`, the nearest intersection of the line along its (area-weighted) vertex normal
// with `aligned_suspect` within `bound` either way; else the closest suspect point when it lies within bound / 4
// and not on the suspect's boundary; else erased. Each point found is lifted onto the Phong tessellation of
// the suspect (shape factor 1/2), so that long flat triangles do not read as a move. `aligned_suspect` is in
// the reference's frame and may be non-manifold.
Resampling resample_at_reference(const Mesh& aligned_suspect, const Mesh& reference, double bound);

// resample_at_reference of `aligned_suspect` turned by each of `degrees` about `axis` through `center`, handed
// to `each(k, resampling)` in order; the suspect's scenes are built once (the reference's vertices and normals
// are turned back instead, the hits turned forward), so that a surface of revolution's turns cost rays only.
void resample_turned(const Mesh& aligned_suspect, const Mesh& reference, double bound, const Vec3& center,
                     const Vec3& axis, const std::vector<double>& degrees,
                     const std::function<void(size_t, const Resampling&)>& each);

// Another tool's operators for the attacks (tested against implementations we did not write), from Open3D in the
// same run-time module: vertex clustering with cubic cells of side `cell` (absolute; the cell's vertices
// averaged, faces that collapse dropped: the result may be non-manifold) and quadric decimation to
// `target_faces` triangles. Faces with a repeated corner are dropped from both.
Mesh open3d_vertex_clustering(const Mesh& m, double cell);
Mesh open3d_quadric_decimation(const Mesh& m, int target_faces);

}  // namespace hwm
