// The one file that includes Open3D (its headers are heavy): registration, closest-point resampling and
// Open3D's mesh operators for the informed extraction; the rays (Embree) and the surface moments are in
// surface_geometry.cpp, the module's guarded entry in registration_entry.cpp. See registration.h for the method.
// Built as the run-time module libhwm_registration.so (registration_module.h), so that only the informed
// extraction loads Open3D.
#include "informed/registration.h"
#include "informed/registration_module.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <functional>
#include <map>
#include <memory>

#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/geometry/TriangleMesh.h>
#include <open3d/pipelines/registration/CorrespondenceChecker.h>
#include <open3d/pipelines/registration/Feature.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/RobustKernel.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>
#include <open3d/utility/Logging.h>
#include <open3d/utility/Random.h>

#include <open3d/t/geometry/RaycastingScene.h>

#include <omp.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "informed/surface_geometry.h"

namespace hwm {

using namespace informed_detail;
namespace o3 = open3d;
namespace reg = open3d::pipelines::registration;

namespace {

// Sets OpenMP's thread count to one for its lifetime and restores it after.
class SingleOpenMpThread {
 public:
  SingleOpenMpThread() : threads_(omp_get_max_threads()) { omp_set_num_threads(1); }
  ~SingleOpenMpThread() { omp_set_num_threads(threads_); }
  SingleOpenMpThread(const SingleOpenMpThread&) = delete;
  SingleOpenMpThread& operator=(const SingleOpenMpThread&) = delete;

 private:
  int threads_;
};

Eigen::Vector3d ev(const Vec3& p) { return {p.x, p.y, p.z}; }

// Vertices and face centroids, mapped by `f`: samples of the surface for the point-based stages.
template <class F>
std::shared_ptr<o3::geometry::PointCloud> surface_samples(const Mesh& m, F&& f) {
  auto pc = std::make_shared<o3::geometry::PointCloud>();
  pc->points_.reserve(m.points.size() + m.faces.size());
  for (const Vec3& p : m.points) pc->points_.push_back(ev(f(p)));
  for (const Tri& t : m.faces) pc->points_.push_back(ev(f((m.points[t[0]] + m.points[t[1]] + m.points[t[2]]) / 3.0)));
  return pc;
}

// Open3D's closest-point queries on the triangles of a mesh. Triangles that are degenerate in float (zero
// area: coincident or collinear corners, as quantisation makes them) are left out: Open3D's point-triangle
// distance divides by their area and a NaN trips an Eigen assertion inside libOpen3D that aborts the process
// (`Eigen/AlignedVector3:183 ... m_coeffs.w()==Scalar(0)` after an 11-bit quantisation). A zero-area
// triangle has no point that its edges' neighbours do not have, so nothing is lost. `face_of` maps the
// scene's primitive ids back to the mesh's faces.
struct Scene {
  o3::t::geometry::RaycastingScene scene;
  Vec3 origin;
  std::vector<uint32_t> face_of;
  Scene(const Mesh& m, const Vec3& o, const std::function<Vec3(const Vec3&)>& map = nullptr) : origin(o) {
    const int64_t nv = m.num_vertices();
    const std::vector<float> pf = relative_floats(m, origin, map);
    for (size_t f = 0; f < m.faces.size(); ++f) {
      const float* a = &pf[3 * static_cast<size_t>(m.faces[f][0])];
      const float* b = &pf[3 * static_cast<size_t>(m.faces[f][1])];
      const float* c = &pf[3 * static_cast<size_t>(m.faces[f][2])];
      const float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      const float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
      // |e1 x e2|^2 against |e1|^2 |e2|^2: a sine below 1e-6 is a triangle single precision cannot tell from a
      // segment (computed in double, so that nothing underflows).
      double area2 = 0, l1 = 0, l2 = 0;
      for (int k = 0; k < 3; ++k) {
        area2 += static_cast<double>(n[k]) * n[k];
        l1 += static_cast<double>(e1[k]) * e1[k];
        l2 += static_cast<double>(e2[k]) * e2[k];
      }
      if (std::isfinite(area2) && area2 > 1e-12 * l1 * l2 && l1 > 0 && l2 > 0)
        face_of.push_back(static_cast<uint32_t>(f));
    }
    const int64_t nf = static_cast<int64_t>(face_of.size());
    if (nf == 0) throw MeshError("every triangle has zero area (in single precision): nothing to measure against");
    o3::core::Tensor v({nv, 3}, o3::core::Float32), t({nf, 3}, o3::core::UInt32);
    std::copy(pf.begin(), pf.end(), v.GetDataPtr<float>());
    uint32_t* tp = t.GetDataPtr<uint32_t>();
    for (int64_t i = 0; i < nf; ++i)
      for (int k = 0; k < 3; ++k) tp[3 * i + k] = static_cast<uint32_t>(m.faces[face_of[i]][k]);
    scene.AddTriangles(v, t);
  }
  o3::core::Tensor queries(const std::vector<Vec3>& pts) const {
    o3::core::Tensor q({static_cast<int64_t>(pts.size()), 3}, o3::core::Float32);
    float* p = q.GetDataPtr<float>();
    for (size_t i = 0; i < pts.size(); ++i) {
      const Vec3 d = pts[i] - origin;
      p[3 * i] = static_cast<float>(d.x), p[3 * i + 1] = static_cast<float>(d.y), p[3 * i + 2] = static_cast<float>(d.z);
    }
    return q;
  }
  std::vector<double> distances(const std::vector<Vec3>& pts) {
    if (pts.empty()) return {};
    const o3::core::Tensor d = scene.ComputeDistance(queries(pts));
    const float* dp = d.GetDataPtr<float>();
    return std::vector<double>(dp, dp + pts.size());
  }
};

Similarity3 from_matrix(const Eigen::Matrix4d& m) {
  Similarity3 s;
  const Eigen::Matrix3d a = m.block<3, 3>(0, 0);
  s.scale = std::cbrt(a.determinant());
  if (!(s.scale > 0)) s.scale = a.col(0).norm();
  const Eigen::Matrix3d r = a / s.scale;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s.rotation[3 * i + j] = r(i, j);
  s.translation = Vec3{m(0, 3), m(1, 3), m(2, 3)};
  return s;
}

struct Quiet {  // Open3D prints progress and warnings on stdout by default; the CLI's output is its own
  Quiet() { o3::utility::SetVerbosityLevel(o3::utility::VerbosityLevel::Error); }
};

// The RMS distance (fraction of the diagonal) of `probe` (points relative to `c`) turned about `axis` through `c`
// by 360 k / steps degrees, k = 1 .. steps - 1, to the reference surface: every turn's probes in one query (one
// call per turn cost 0.3 s on a 42k-vertex knob). Entry 0 is the unturned probes' own distance.
std::vector<double> turn_residuals(const std::vector<Eigen::Vector3d>& probe, Scene& scene, const Eigen::Vector3d& c,
                                   const Eigen::Vector3d& axis, int steps, double diag) {
  std::vector<Vec3> q;
  q.reserve(static_cast<size_t>(steps) * probe.size());
  for (int k = 0; k < steps; ++k) {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(2 * M_PI * k / steps, axis).toRotationMatrix();
    for (const Eigen::Vector3d& p : probe) {
      const Eigen::Vector3d r = c + R * p;
      q.push_back(Vec3{r.x(), r.y(), r.z()});
    }
  }
  const std::vector<double> d = scene.distances(q);
  std::vector<double> rms(steps, 0.0);
  for (int k = 0; k < steps; ++k) {
    double sum2 = 0;
    for (size_t i = 0; i < probe.size(); ++i) sum2 += d[k * probe.size() + i] * d[k * probe.size() + i];
    rms[k] = std::sqrt(sum2 / probe.size()) / diag;
  }
  return rms;
}

// The exact axis of a surface of revolution near (`axis` through `c`): the reference's samples turned by 90
// degrees about it are registered back onto themselves (point to plane), which can only slide them about the
// true axis; that rotation's axis, and the point of it nearest `c`.
std::pair<Eigen::Vector3d, Eigen::Vector3d> fit_axis(const o3::geometry::PointCloud& fine, const Eigen::Vector3d& c,
                                                      const Eigen::Vector3d& axis, double distance) {
  const Eigen::Matrix3d R0 = Eigen::AngleAxisd(M_PI / 2, axis).toRotationMatrix();
  Eigen::Matrix4d start = Eigen::Matrix4d::Identity();
  start.block<3, 3>(0, 0) = R0;
  start.block<3, 1>(0, 3) = c - R0 * c;
  const Eigen::Matrix4d t = reg::RegistrationICP(fine, fine, distance, start, reg::TransformationEstimationPointToPlane(),
                                                 reg::ICPConvergenceCriteria(1e-9, 1e-9, 50))
                                .transformation_;
  const Eigen::Matrix3d R = t.block<3, 3>(0, 0);
  Eigen::Vector3d a = Eigen::AngleAxisd(R).axis();
  if (a.dot(axis) < 0) a = -a;
  // Points x on the axis satisfy (I - R) x = t; the least change from c (I - R has rank 2).
  const Eigen::Matrix3d A = Eigen::Matrix3d::Identity() - R;
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  svd.setThreshold(1e-6);
  const Eigen::Vector3d center = c + svd.solve(Eigen::Vector3d(t.block<3, 1>(0, 3)) - A * c);
  return {center, a.normalized()};
}

// Rotations about the principal axes of the reference's samples through `centroid`, in steps of 360 /
// symmetry_scan_steps degrees, under which at most 200 of the samples land within symmetry_residual (RMS) of the
// reference's own surface (or within `threshold`, when the winner itself lies further off): the local minima of
// that residual along each axis. An axis about which every turn stays within the threshold is fitted
// (fit_axis, on `fine`) and, when every turn about the fitted axis stays within continuous_residual, kept as
// one continuous symmetry instead. More than max_alternatives discrete ones are thinned evenly.
std::vector<Symmetry> find_symmetries(const o3::geometry::PointCloud& samples, const o3::geometry::PointCloud& fine,
                                      Scene& scene, const Vec3& centroid, double diag, const RegistrationOptions& o,
                                      double threshold) {
  const size_t n = samples.points_.size();
  if (n < 3 || o.symmetry_scan_steps < 4) return {};
  const Eigen::Vector3d c = ev(centroid);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : samples.points_) cov += (p - c) * (p - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(cov);
  const size_t stride = std::max<size_t>(1, n / 200);
  std::vector<Eigen::Vector3d> probe;
  for (size_t i = 0; i < n; i += stride) probe.push_back(samples.points_[i] - c);
  const int steps = o.symmetry_scan_steps;
  std::vector<Symmetry> found, continuous;
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Vector3d a = pca.eigenvectors().col(axis).normalized();
    const std::vector<double> rms = turn_residuals(probe, scene, c, a, steps, diag);
    if (*std::max_element(rms.begin() + 1, rms.end()) < threshold && continuous.empty()) {
      const auto [center, fitted] = fit_axis(fine, c, a, 0.05 * diag);
      std::vector<Eigen::Vector3d> about;
      for (const Eigen::Vector3d& p : probe) about.push_back(p + c - center);
      const std::vector<double> turned = turn_residuals(about, scene, center, fitted, steps, diag);
      const double worst = *std::max_element(turned.begin() + 1, turned.end());
      if (worst <= o.continuous_residual) {
        Symmetry s;
        s.axis = Vec3{fitted.x(), fitted.y(), fitted.z()};
        s.rms_residual = worst;
        s.continuous = true;
        s.center = Vec3{center.x(), center.y(), center.z()};
        continuous.push_back(s);
        continue;
      }
    }
    // A minimum next to the identity (one step either way) is the identity's own basin, not a symmetry.
    for (int k = 2; k < steps - 1; ++k) {
      const int prev = k - 1, next = k + 1;
      const bool minimum = rms[k] <= rms[prev] && rms[k] <= rms[next];
      if (minimum && rms[k] < threshold) {
        Symmetry s;
        s.axis = Vec3{a.x(), a.y(), a.z()};
        s.angle_deg = 360.0 * k / steps;
        s.rms_residual = rms[k];
        s.center = centroid;
        found.push_back(s);
      }
    }
  }
  if (static_cast<int>(found.size()) > o.max_alternatives && o.max_alternatives > 0) {
    std::vector<Symmetry> thinned;
    const double step = static_cast<double>(found.size()) / o.max_alternatives;
    for (int i = 0; i < o.max_alternatives; ++i) thinned.push_back(found[static_cast<size_t>(i * step)]);
    found = std::move(thinned);
  }
  found.insert(found.begin(), continuous.begin(), continuous.end());
  return found;
}

}  // namespace

namespace {

// One registration (registration.h): the reference prepared once (downsampled samples with FPFH for the
// global stage, denser ones for ICP, a closest-point scene for the residuals), a global stage per scale
// correction, ICP on the best, then the shape's symmetric images screened and refined, and the alternatives
// nearly as good as the winner kept for the mark to decide between.
class Registrar {
 public:
  Registrar(const Mesh& suspect, const Mesh& reference, const RegistrationOptions& o, Progress& progress)
      : suspect_(suspect), reference_(reference), o_(o), progress_(progress),
        ms_(surface_moments(suspect, "the suspect")), mr_(surface_moments(reference, "the reference")),
        diag_(bounding_box(reference.points).diagonal()), v_(o.voxel * diag_), ref_scene_(reference, mr_.centroid) {
    out_.diagonal = diag_;
  }

  // Normals of the reference's samples from the mesh (vertex normals, face normals), averaged by the voxel grid;
  // the FPFH features only for the global stage.
  void prepare_reference(bool features = true) {
    auto ref_samples = surface_samples(reference_, [](const Vec3& p) { return p; });
    const std::vector<Vec3> ref_vn = vertex_normals(reference_.points, reference_.faces);
    for (const Vec3& n : ref_vn) ref_samples->normals_.push_back(ev(n));
    for (const Tri& f : reference_.faces) {
      const Vec3 n = face_normal(reference_.points, f);
      const double l = norm(n);
      ref_samples->normals_.push_back(ev(l > 0 ? n / l : Vec3{}));
    }
    ref_down_ = ref_samples->VoxelDownSample(v_);
    ref_down_->NormalizeNormals();
    if (features) ref_fpfh_ = reg::ComputeFPFHFeature(*ref_down_, o3::geometry::KDTreeSearchParamHybrid(5 * v_, 100));
    ref_fine_ = ref_samples->VoxelDownSample(v_ / 4);
    ref_fine_->NormalizeNormals();
    progress_.update(0.1);
  }

  // A candidate whose global stage already puts most of the suspect's samples on the reference is refined at
  // once; otherwise every correction's global stage runs, and the two best are refined.
  void align() {
    constexpr double kConvincing = 0.6;
    std::vector<Candidate> tried;
    for (double correction : o_.scale_corrections) {
      progress_.check();
      tried.push_back(global_stage(correction));
      progress_.update(0.1 + 0.8 * tried.size() / o_.scale_corrections.size());
      if (tried.back().fitness >= kConvincing && refine(tried.back())) return;
    }
    std::stable_sort(tried.begin(), tried.end(), [](const Candidate& a, const Candidate& b) { return a.fitness > b.fitness; });
    int refined_count = 0;
    for (Candidate& c : tried) {
      if (c.refined) continue;
      progress_.check();
      if (refine(c) || ++refined_count == 2) break;
    }
  }

  // The fine stage alone, from a given pose (RegistrationOptions::start).
  Registration refine_from(const Similarity3& start) {
    Eigen::Matrix4d n = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) n(i, j) = start.scale * start.rotation[3 * i + j];
    n.block<3, 1>(0, 3) = ev(start.translation);
    const auto samples = surface_samples(suspect_, [&](const Vec3& p) { return start.apply(p); });
    icp(samples->VoxelDownSample(v_ / 4), Eigen::Matrix4d::Identity(), n, 1.0);
    const Refined& w = refined_[best_];
    out_.transform = w.pose.transform;
    out_.overlap = w.pose.overlap;
    out_.rms_residual = w.pose.rms_residual;
    return out_;
  }

  // The shape's symmetries: the winning pose composed with each is refined too; the poses nearly as good as
  // the best become the alternatives that the mark decides between.
  Registration finish() {
    if (best_ < 0) return out_;
    refine_symmetric_images();
    const Refined& w = refined_[best_];
    out_.transform = w.pose.transform;
    out_.overlap = w.pose.overlap;
    out_.rms_residual = w.pose.rms_residual;
    out_.scale_correction = w.correction;
    keep_alternatives();
    return out_;
  }

 private:
  struct Candidate {
    double correction = 1;
    Eigen::Matrix4d normalise, global;
    std::shared_ptr<o3::geometry::PointCloud> samples;
    double fitness = 0;
    bool refined = false;
  };
  struct Refined {
    Pose pose;
    double score = 0, correction = 1;
    Eigen::Matrix4d t, normalise;  // t: the normalised suspect to the reference
    std::shared_ptr<o3::geometry::PointCloud> fine;
  };

  // Global stage for one scale correction: the suspect scaled about its centroid into the reference's frame,
  // FPFH matched by RANSAC (rigid, the scale being fixed by the correction).
  Candidate global_stage(double correction) {
    Candidate c;
    c.correction = correction;
    const double k = mr_.radius / ms_.radius * correction;
    c.normalise = Eigen::Matrix4d::Identity();
    c.normalise.block<3, 3>(0, 0) *= k;
    c.normalise.block<3, 1>(0, 3) = ev(mr_.centroid) - k * ev(ms_.centroid);
    c.samples = surface_samples(suspect_, [&](const Vec3& p) { return (p - ms_.centroid) * k + mr_.centroid; });
    auto down = c.samples->VoxelDownSample(v_);
    down->EstimateNormals(o3::geometry::KDTreeSearchParamHybrid(2 * v_, 30));
    auto fpfh = reg::ComputeFPFHFeature(*down, o3::geometry::KDTreeSearchParamHybrid(5 * v_, 100));
    // Open3D's RANSAC draws its samples from one seeded generator shared by its OpenMP threads, so with more
    // than one thread the draws, and the pose found, depend on how the threads were scheduled (a test of a
    // nearly symmetric knob landed 1.9e-4 of the diagonal off under load and 1e-5 idle). On one thread the
    // same seed gives the same pose on every machine and at any load.
    const SingleOpenMpThread one_thread;
    o3::utility::random::Seed(o_.seed);
    const reg::CorrespondenceCheckerBasedOnEdgeLength by_length(0.9);
    const reg::CorrespondenceCheckerBasedOnDistance by_distance(1.5 * v_);
    const reg::RegistrationResult g = reg::RegistrationRANSACBasedOnFeatureMatching(
        *down, *ref_down_, *fpfh, *ref_fpfh_, true, 1.5 * v_, reg::TransformationEstimationPointToPoint(false), 3,
        {by_length, by_distance}, reg::RANSACConvergenceCriteria(o_.ransac_iterations, 0.999));
    c.global = g.transformation_;
    c.fitness = g.fitness_;
    ++out_.candidates;
    return c;
  }

  bool refine(Candidate& c) {
    c.refined = true;
    return icp(c.samples->VoxelDownSample(v_ / 4), c.global, c.normalise, c.correction) >= o_.good_overlap;
  }

  // Fine stage: point to point with the scale on denser samples, then point to plane with a robust kernel;
  // the pose is judged by the aligned suspect's vertices against the reference surface. Returns its overlap.
  // `plane_only`: the last stage alone (rigid: the scale stays the start's).
  double icp(const std::shared_ptr<o3::geometry::PointCloud>& fine, Eigen::Matrix4d t, const Eigen::Matrix4d& normalise,
             double correction, bool plane_only = false) {
    const double v = v_;
    if (!plane_only) {
      t = reg::RegistrationICP(*fine, *ref_fine_, 2 * v, t, reg::TransformationEstimationPointToPoint(true),
                               reg::ICPConvergenceCriteria(1e-6, 1e-6, 30))
              .transformation_;
      t = reg::RegistrationICP(*fine, *ref_fine_, v / 2, t, reg::TransformationEstimationPointToPoint(true),
                               reg::ICPConvergenceCriteria(1e-7, 1e-7, 30))
              .transformation_;
    }
    t = reg::RegistrationICP(*fine, *ref_fine_, v / 2, t,
                             reg::TransformationEstimationPointToPlane(std::make_shared<reg::TukeyLoss>(v / 4)),
                             reg::ICPConvergenceCriteria(1e-8, 1e-8, 30))
            .transformation_;
    // A stage left without correspondences can hand back a matrix that is not finite; such a pose is dropped
    // (its aligned suspect would have no triangle with area).
    if (!t.allFinite() || !(t * normalise).allFinite()) return 0;
    Refined r;
    r.t = t, r.normalise = normalise, r.fine = fine, r.correction = correction;
    r.pose.transform = from_matrix(t * normalise);
    if (!std::isfinite(r.pose.transform.scale) || !(r.pose.transform.scale > 0)) return 0;
    std::vector<Vec3> moved(suspect_.points.size());
    for (size_t i = 0; i < moved.size(); ++i) moved[i] = r.pose.transform.apply(suspect_.points[i]);
    const std::vector<double> d = ref_scene_.distances(moved);
    double sum2 = 0;
    int inliers = 0;
    for (double x : d) {
      sum2 += x * x;
      inliers += x <= o_.inlier_distance * diag_;
    }
    r.pose.overlap = d.empty() ? 0 : static_cast<double>(inliers) / d.size();
    r.pose.rms_residual = d.empty() ? 0 : std::sqrt(sum2 / d.size()) / diag_;
    r.score = r.pose.overlap - r.pose.rms_residual;  // overlap first; the residual breaks near-ties
    ++out_.poses_refined;
    refined_.push_back(std::move(r));
    if (best_ < 0 || refined_.back().score > refined_[best_].score) best_ = static_cast<int>(refined_.size()) - 1;
    return refined_.back().pose.overlap;
  }

  // A coarse ICP (the global stage's voxels) from `start`, judged on at most 4000 of the suspect's vertices:
  // the RMS residual and the pose.
  std::pair<double, Eigen::Matrix4d> screen(const o3::geometry::PointCloud& coarse, const Refined& winner,
                                            const Eigen::Matrix4d& start) {
    const double v = v_;
    Eigen::Matrix4d t = reg::RegistrationICP(coarse, *ref_down_, 2 * v, start, reg::TransformationEstimationPointToPoint(false),
                                             reg::ICPConvergenceCriteria(1e-6, 1e-6, 20))
                            .transformation_;
    t = reg::RegistrationICP(coarse, *ref_down_, v / 2, t, reg::TransformationEstimationPointToPlane(),
                             reg::ICPConvergenceCriteria(1e-7, 1e-7, 20))
            .transformation_;
    if (!t.allFinite()) return std::make_pair(std::numeric_limits<double>::infinity(), start);
    const Similarity3 sim = from_matrix(t * winner.normalise);
    const size_t stride = std::max<size_t>(1, suspect_.points.size() / 4000);
    std::vector<Vec3> moved;
    for (size_t i = 0; i < suspect_.points.size(); i += stride) moved.push_back(sim.apply(suspect_.points[i]));
    double sum2 = 0;
    for (double x : ref_scene_.distances(moved)) sum2 += x * x;
    return std::make_pair(std::sqrt(sum2 / std::max<size_t>(1, moved.size())) / diag_, t);
  }

  // A surface of revolution: the suspect's own axis (fit_axis on its samples in the winner's pose) is put on the
  // reference's and the fine stage run again from there; the better pose wins. A cropped vase's fine stage
  // can settle tilted or slid along the axis, 1e-3 of the diagonal off where the mark is 4e-4.
  void refine_on_axis(const Symmetry& sym) {
    const Refined winner = refined_[best_];
    auto aligned = std::make_shared<o3::geometry::PointCloud>(*winner.fine);
    aligned->Transform(winner.t);
    aligned->EstimateNormals(o3::geometry::KDTreeSearchParamHybrid(v_ / 2, 30));
    const Eigen::Vector3d c_ref = ev(sym.center), a_ref = ev(sym.axis);
    const auto [c_s, a_s] = fit_axis(*aligned, c_ref, a_ref, 0.05 * diag_);
    const Eigen::Matrix3d R = Eigen::Quaterniond::FromTwoVectors(a_s, a_ref).toRotationMatrix();
    const Eigen::Vector3d foot = c_ref + a_ref * a_ref.dot(c_s - c_ref);
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    M.block<3, 3>(0, 0) = R;
    M.block<3, 1>(0, 3) = foot - R * c_s;
    try {
      icp(winner.fine, M * winner.t, winner.normalise, winner.correction);
      // The scale of a profile that the crop shortened is weakly held (a vase cropped to 70% settled 0.56% small
      // and slid along its axis): the best pose scaled about its samples' centroid by a few tenths of a percent
      // either way, each refined rigidly, until no step lowers the residual (at most 6 steps of each size).
      for (double step : {0.004, 0.0015}) {
        for (int steps = 0, improved = 1; improved && steps < 6; ++steps) {
          improved = 0;
          const Refined base = refined_[best_];
          for (double f : {1 - step, 1 + step}) {
            auto moved = std::make_shared<o3::geometry::PointCloud>(*base.fine);
            moved->Transform(base.t);
            const Eigen::Vector3d c = moved->GetCenter();
            Eigen::Matrix4d S = Eigen::Matrix4d::Identity();
            S.block<3, 3>(0, 0) *= f;
            S.block<3, 1>(0, 3) = c - f * c;
            const int before = best_;
            icp(base.fine, S * base.t, base.normalise, base.correction, true);
            if (best_ != before) {
              improved = 1;
              break;
            }
          }
        }
      }
    } catch (const std::exception&) {
    }
  }

  // Every turn about each symmetry axis found, not only the symmetries: where the shape is nearly a surface of
  // revolution (a bolt: a shank and a small hexagonal head), the global stage can land turned by an angle that
  // is no symmetry (30 degrees), and only a turn that is not one of them undoes it.
  // About a continuous symmetry's fitted axis too: against a watermarked reference one of its turns screens
  // clearly best and snaps onto the mark (4e-6 of the diagonal on a vase, against 4e-4 for the others).
  // Each turn also after a half turn about an axis perpendicular to the symmetry axis: a part that is also
  // symmetric top to bottom (six lobes, mirrored) has half turns about horizontal axes as symmetries, one per
  // lobe, and a half turn about any one perpendicular axis composed with every turn reaches them all (a
  // decimated six-lobed part read the wrong one of its 12 poses without them).
  struct Turn {
    Vec3 axis, center;
    double angle;
    bool flipped;
  };
  std::vector<Turn> turns_about_symmetry_axes() const {
    std::vector<Turn> turns;
    std::vector<Vec3> axes;
    for (const Symmetry& sym : out_.symmetries) {
      bool known = false;
      for (const Vec3& a : axes) known = known || std::abs(dot(a, sym.axis)) > 0.99;
      if (known) continue;
      axes.push_back(sym.axis);
      for (bool flipped : {false, true})
        for (int k = flipped ? 0 : 1; k < o_.symmetry_steps; ++k)
          turns.push_back({sym.axis, sym.center, 360.0 * k / o_.symmetry_steps, flipped});
    }
    return turns;
  }
  // The rigid map of a turn, about its axis through its centre (after the half turn when flipped).
  static Eigen::Matrix4d turn_matrix(const Turn& turn) {
    const Eigen::Vector3d a = ev(turn.axis).normalized();
    Eigen::Matrix3d R = Eigen::AngleAxisd(turn.angle * M_PI / 180, a).toRotationMatrix();
    if (turn.flipped) {
      const Eigen::Vector3d p = a.unitOrthogonal();
      R = R * Eigen::AngleAxisd(M_PI, p).toRotationMatrix();
    }
    Eigen::Matrix4d S = Eigen::Matrix4d::Identity();
    S.block<3, 3>(0, 0) = R;
    S.block<3, 1>(0, 3) = ev(turn.center) - R * ev(turn.center);
    return S;
  }

  // A winner that does not match the reference at all (another shape) is not a symmetric image of a match: its
  // images are not tried, so that they cannot make another shape fit. Each image is screened (a full ICP took
  // 0.9 s on a 42k-vertex knob); only those that screen within tolerance of the best are refined in full.
  void refine_symmetric_images() {
    const bool matches = refined_[best_].pose.rms_residual <= o_.symmetry_max_residual &&
                         refined_[best_].pose.overlap >= o_.symmetry_min_overlap;
    if (!o_.symmetry || !matches) return;
    // A winner this far off the surface may be a symmetric image that far from the truth.
    const double threshold = std::max(o_.symmetry_residual, 2 * refined_[best_].pose.rms_residual);
    out_.symmetries = find_symmetries(*ref_down_, *ref_fine_, ref_scene_, mr_.centroid, diag_, o_, threshold);
    if (!out_.symmetries.empty() && out_.symmetries.front().continuous) refine_on_axis(out_.symmetries.front());
    const Refined winner = refined_[best_];
    const auto coarse = winner.fine->VoxelDownSample(v_);
    std::vector<std::pair<double, Eigen::Matrix4d>> images;
    // The winner's own screened residual, the yardstick for its images (only where there are images).
    double least = std::numeric_limits<double>::infinity();
    const std::vector<Turn> turns = turns_about_symmetry_axes();
    if (!turns.empty()) least = screen(*coarse, winner, winner.t).first;
    for (const Turn& turn : turns) {
      progress_.check();
      const Eigen::Matrix4d S = turn_matrix(turn);
      // An image Open3D cannot process (it throws on a degenerate cloud) is skipped, not the extraction.
      try {
        images.push_back(screen(*coarse, winner, S * winner.t));
        least = std::min(least, images.back().first);
      } catch (const std::exception&) {
      }
    }
    std::stable_sort(images.begin(), images.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    int full = 0;
    for (const auto& [rms, t] : images) {
      if (rms > least + std::max(least, o_.pose_tolerance) || full == o_.max_refined_images) break;
      progress_.check();
      try {
        icp(winner.fine, t, winner.normalise, winner.correction);
      } catch (const std::exception&) {
      }
      ++full;
    }
  }

  // Alternatives: nearly as good, and not the same pose again (the suspect's bounding-box corners land within
  // 0.2% of the diagonal of where another kept pose puts them).
  // A surface of revolution keeps none: every turn is as good to the geometry, and the informed reading
  // searches the turns by the mark instead (informed.h).
  void keep_alternatives() {
    if (!out_.symmetries.empty() && out_.symmetries.front().continuous) return;
    const Refined& w = refined_[best_];
    std::vector<int> order(refined_.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return refined_[a].score > refined_[b].score; });
    const BoundingBox box = bounding_box(suspect_.points);
    auto corners = [&](const Similarity3& s) {
      std::vector<Vec3> c;
      for (int k = 0; k < 8; ++k)
        c.push_back(s.apply(Vec3{k & 1 ? box.max.x : box.min.x, k & 2 ? box.max.y : box.min.y, k & 4 ? box.max.z : box.min.z}));
      return c;
    };
    std::vector<std::vector<Vec3>> kept{corners(w.pose.transform)};
    const double tolerance = std::max(w.pose.rms_residual, o_.pose_tolerance);
    for (int i : order) {
      const Refined& r = refined_[i];
      if (i == best_ || static_cast<int>(out_.alternatives.size()) >= o_.max_alternatives) continue;
      if (r.pose.rms_residual > w.pose.rms_residual + tolerance || r.pose.overlap < w.pose.overlap - 0.05) continue;
      const std::vector<Vec3> c = corners(r.pose.transform);
      bool same = false;
      for (const std::vector<Vec3>& k : kept) {
        double far = 0;
        for (int q = 0; q < 8; ++q) far = std::max(far, norm(c[q] - k[q]));
        same = same || far < 0.002 * diag_;
      }
      if (same) continue;
      kept.push_back(c);
      out_.alternatives.push_back(r.pose);
    }
  }

  const Mesh& suspect_;
  const Mesh& reference_;
  const RegistrationOptions& o_;
  Progress& progress_;
  const Moments ms_, mr_;
  const double diag_, v_;
  Registration out_;
  std::shared_ptr<o3::geometry::PointCloud> ref_down_, ref_fine_;
  std::shared_ptr<reg::Feature> ref_fpfh_;
  Scene ref_scene_;
  std::vector<Refined> refined_;
  int best_ = -1;
};

}  // namespace

Registration register_to_reference_open3d(const Mesh& suspect, const Mesh& reference, const RegistrationOptions& o,
                                          Progress& progress) {
  static const Quiet quiet;
  // Every Open3D stage on one OpenMP thread: its parallel reductions (ICP's sums, the normals) add in an order
  // that depends on the thread count and scheduling, and near a tie between a symmetric shape's images a
  // last-digit difference picked another pose (a vase read intact once and failed the next run).
  const SingleOpenMpThread one_thread;
  Registrar r(suspect, reference, o, progress);
  if (o.start) {
    r.prepare_reference(false);
    return r.refine_from(*o.start);
  }
  r.prepare_reference();
  r.align();
  return r.finish();
}

namespace {

// The aligned suspect's surface, built once for any number of resamplings (registration.h:
// resample_at_reference): its closest-point and ray scenes, vertex normals and boundary edges.
class SuspectSurface {
 public:
  SuspectSurface(const Mesh& aligned_suspect, const Vec3& origin)
      : s_(aligned_suspect), origin_(origin), closest_(aligned_suspect, origin), rays_(aligned_suspect, origin),
        normal_(vertex_normals(aligned_suspect.points, aligned_suspect.faces)) {
    for (const Tri& f : s_.faces)
      for (int k = 0; k < 3; ++k) edges_.push_back(std::minmax(f[k], f[(k + 1) % 3]));
    std::sort(edges_.begin(), edges_.end());
  }

  // The suspect at `points` (the reference's vertices, or those turned into the suspect's frame) along
  // `normal`; a hit is mapped by `back` (the identity, or the turn) before it is stored.
  Resampling at(const std::vector<Vec3>& points, const std::vector<Vec3>& normal, double bound,
                const std::function<Vec3(const Vec3&)>& back) {
    const int n = static_cast<int>(points.size());
    Resampling r;
    r.points.resize(n);
    r.erased.assign(n, 1);
    r.distance.assign(n, std::numeric_limits<double>::quiet_NaN());
    // Two rays per vertex, along the normal and against it.
    std::vector<RayScene::Hit> hit(2 * static_cast<size_t>(n));
    tbb::parallel_for(tbb::blocked_range<int>(0, n, 1024), [&](const tbb::blocked_range<int>& range) {
      for (int i = range.begin(); i < range.end(); ++i)
        for (int s = 0; s < 2; ++s) hit[2 * i + s] = rays_.cast(points[i] - origin_, normal[i] * (s ? -1.0 : 1.0));
    });
    auto store = [&](int i, const Vec3& p) {
      r.points[i] = back(p);
      r.distance[i] = norm(p - points[i]);
      r.erased[i] = 0;
    };
    std::vector<int> missed;
    for (int i = 0; i < n; ++i) {
      const double up = hit[2 * i].t, down = hit[2 * i + 1].t;
      const double t = std::min(up, down);
      if (std::isfinite(t) && t <= bound) {
        const RayScene::Hit& h = hit[up <= down ? 2 * i : 2 * i + 1];
        const double sign = up <= down ? 1.0 : -1.0;
        store(i, lifted(points[i] + normal[i] * (sign * t), h.prim, h.u, h.w));
        ++r.by_ray;
      } else {
        missed.push_back(i);
      }
    }
    if (!missed.empty()) {
      // The closest point, unless it lies on the suspect's boundary (the surface ends there: cropped or a hole).
      std::vector<Vec3> q(missed.size());
      for (size_t k = 0; k < missed.size(); ++k) q[k] = points[missed[k]];
      const auto cp = closest_.scene.ComputeClosestPoints(closest_.queries(q));
      const float* pts = cp.at("points").GetDataPtr<float>();
      const uint32_t* prim = cp.at("primitive_ids").GetDataPtr<uint32_t>();
      const float* uv = cp.at("primitive_uvs").GetDataPtr<float>();
      constexpr double kOnEdge = 1e-5;
      for (size_t k = 0; k < missed.size(); ++k) {
        const int i = missed[k];
        const Vec3 c = Vec3{pts[3 * k], pts[3 * k + 1], pts[3 * k + 2]} + origin_;
        const double dist = norm(c - points[i]);
        if (!(dist <= bound / 4) || prim[k] >= closest_.face_of.size()) continue;
        const uint32_t face = closest_.face_of[prim[k]];
        const Tri& f = s_.faces[face];
        const double u = uv[2 * k], w = uv[2 * k + 1], b0 = 1 - u - w;  // p = b0 v0 + u v1 + w v2
        const bool on_boundary = (b0 < kOnEdge && boundary(f[1], f[2])) || (u < kOnEdge && boundary(f[0], f[2])) ||
                                 (w < kOnEdge && boundary(f[0], f[1]));
        if (on_boundary) continue;
        store(i, lifted(c, face, u, w));
        ++r.by_closest;
      }
    }
    for (int i = 0; i < n; ++i)
      if (r.erased[i]) r.points[i] = back(points[i]);
    r.erased_count = static_cast<int>(std::count(r.erased.begin(), r.erased.end(), 1));
    return r;
  }

 private:
  // A flat triangle cuts the chord under a curved surface: a suspect of long edges (vertex clustering,
  // remeshing) lies inside the reference by a sagitta that would read as a mark. The hit is lifted onto the
  // Phong tessellation of the suspect (Boubekeur and Alexa 2008) with shape factor 1/2, which is exact to
  // second order on a sphere: q + 1/2 sum_k w_k ((p_k - q) . n_k) n_k, n_k the suspect's vertex normals.
  Vec3 lifted(const Vec3& q, uint32_t prim, double u, double w) const {
    if (prim >= s_.faces.size()) return q;
    const Tri& f = s_.faces[prim];
    const double b[3] = {1 - u - w, u, w};
    Vec3 lift;
    for (int k = 0; k < 3; ++k) {
      const Vec3& nk = normal_[f[k]];
      lift += nk * (b[k] * dot(s_.points[f[k]] - q, nk));
    }
    return q + lift * 0.5;
  }
  // An edge of one face only.
  bool boundary(int a, int b) const {
    const std::pair<int, int> e = std::minmax(a, b);
    const auto range = std::equal_range(edges_.begin(), edges_.end(), e);
    return range.second - range.first == 1;
  }

  const Mesh& s_;
  const Vec3 origin_;
  Scene closest_;
  const RayScene rays_;
  const std::vector<Vec3> normal_;
  std::vector<std::pair<int, int>> edges_;  // every face's edges, sorted (an edge listed once is a boundary)
};

}  // namespace

Resampling resample_at_reference_open3d(const Mesh& aligned_suspect, const Mesh& reference, double bound) {
  static const Quiet quiet;
  SuspectSurface surface(aligned_suspect, bounding_box(reference.points).center());
  return surface.at(reference.points, vertex_normals(reference.points, reference.faces), bound,
                    [](const Vec3& p) { return p; });
}

void resample_turned_open3d(const Mesh& aligned_suspect, const Mesh& reference, double bound, const Vec3& center,
                            const Vec3& axis, const std::vector<double>& degrees,
                            const std::function<void(size_t, const Resampling&)>& each) {
  static const Quiet quiet;
  SuspectSurface surface(aligned_suspect, bounding_box(reference.points).center());
  const std::vector<Vec3> normal = vertex_normals(reference.points, reference.faces);
  const Eigen::Vector3d c = ev(center), a = ev(axis).normalized();
  auto apply = [](const Eigen::Matrix3d& R, const Eigen::Vector3d& o, const Vec3& p) {
    const Eigen::Vector3d q = R * (ev(p) - o) + o;
    return Vec3{q.x(), q.y(), q.z()};
  };
  std::vector<Vec3> points(reference.points.size()), normals(normal.size());
  for (size_t k = 0; k < degrees.size(); ++k) {
    // Turning the suspect by R is turning the reference's vertices and normals back by R^T, then the hits by R.
    const Eigen::Matrix3d R = Eigen::AngleAxisd(degrees[k] * M_PI / 180, a).toRotationMatrix();
    const Eigen::Matrix3d Rt = R.transpose();
    for (size_t i = 0; i < points.size(); ++i) {
      points[i] = apply(Rt, c, reference.points[i]);
      normals[i] = apply(Rt, Eigen::Vector3d::Zero(), normal[i]);
    }
    each(k, surface.at(points, normals, bound, [&](const Vec3& p) { return apply(R, c, p); }));
  }
}

namespace {
o3::geometry::TriangleMesh to_open3d(const Mesh& m) {
  o3::geometry::TriangleMesh t;
  for (const Vec3& p : m.points) t.vertices_.push_back(ev(p));
  for (const Tri& f : m.faces) t.triangles_.emplace_back(f[0], f[1], f[2]);
  return t;
}
Mesh from_open3d(const o3::geometry::TriangleMesh& t) {
  Mesh m;
  for (const Eigen::Vector3d& p : t.vertices_) m.points.push_back({p.x(), p.y(), p.z()});
  for (const Eigen::Vector3i& f : t.triangles_)
    if (f[0] != f[1] && f[1] != f[2] && f[0] != f[2]) m.faces.push_back({f[0], f[1], f[2]});
  return m;
}
}  // namespace

Mesh vertex_clustering_open3d(const Mesh& m, double cell) {
  static const Quiet quiet;
  if (!(cell > 0)) throw ParameterError("vertex clustering needs a positive cell size");
  return from_open3d(*to_open3d(m).SimplifyVertexClustering(cell));
}

Mesh quadric_decimation_open3d(const Mesh& m, int target_faces) {
  static const Quiet quiet;
  if (target_faces < 1) throw ParameterError("quadric decimation needs at least one face to keep");
  return from_open3d(*to_open3d(m).SimplifyQuadricDecimation(target_faces, 1e30, 1.0));
}

}  // namespace hwm
