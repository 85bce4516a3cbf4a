#include "wavelet/partial_analysis.h"

#include <algorithm>
#include <array>

#include "core/error.h"
#include "core/topology.h"

namespace hwm {

namespace {

constexpr signed char kUnknown = 0, kEven = 1, kOdd = 2;

struct Group {
  int middle = -1;
  std::array<int, 3> odd{}, even{};  // odd[i] = middle's vertex i; even[i] = apex of the corner across edge i
  std::array<int, 3> corner{};       // corner faces
};

class Grower {
 public:
  Grower(const Mesh& m, const std::vector<int>& opp) : m_(m), opp_(opp) {
    const int nv = m.num_vertices(), nf = static_cast<int>(m.faces.size());
    face_count_.assign(nv, 0);
    boundary_.assign(nv, 0);
    for (int f = 0; f < nf; ++f)
      for (int i = 0; i < 3; ++i) {
        ++face_count_[m.faces[f][i]];
        if (opp_[3 * f + i] < 0) boundary_[m.faces[f][i]] = boundary_[m.faces[f][(i + 1) % 3]] = 1;
      }
    label_.assign(nv, kUnknown);
    face_used_.assign(nf, 0);
    edge_of_odd_a_.assign(nv, -1);
    edge_of_odd_b_.assign(nv, -1);
  }

  bool regular(int v) const { return face_count_[v] == (boundary_[v] ? 3 : 6); }

  // The face three steps around interior vertex v from face f (the other middle triangle of an odd vertex),
  // or -1 when the fan is open before that.
  int opposite_in_fan(int f, int v) const {
    for (int step = 0; step < 3; ++step) {
      int k = 0;
      while (m_.faces[f][k] != v) ++k;
      const int o = opp_[3 * f + k];
      if (o < 0) return -1;
      f = o / 3;
    }
    return f;
  }

  // A candidate group around middle face f, checked locally and against the labels so far. `extraordinary`
  // is set when it fails because an interior vertex that would be odd is not regular: where the structure is
  // intact that happens only next to an edit, while a region labelled shifted meets it at every even
  // extraordinary vertex.
  bool candidate(int f, Group& g, bool* extraordinary = nullptr) const {
    if (f < 0 || face_used_[f]) return false;
    const Tri& t = m_.faces[f];
    g.middle = f;
    for (int i = 0; i < 3; ++i) {
      g.odd[i] = t[i];
      if (!regular(t[i]) && !boundary_[t[i]] && extraordinary) *extraordinary = true;
      if (!regular(t[i]) || label_[t[i]] == kEven) return false;
      const int o = opp_[3 * f + i];
      if (o < 0) return false;
      g.corner[i] = o / 3;
      if (face_used_[g.corner[i]]) return false;
      g.even[i] = m_.faces[o / 3][(o % 3 + 2) % 3];
      if (label_[g.even[i]] == kOdd) return false;
    }
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k)
        if (g.even[i] == g.odd[k] || (k != i && g.even[i] == g.even[k])) return false;
    // Each odd vertex splits the coarse edge between the apexes on either side of it, the same pair from both
    // of its middle triangles.
    for (int i = 0; i < 3; ++i) {
      const int m = g.odd[i], a = g.even[(i + 2) % 3], b = g.even[i];
      if (edge_of_odd_a_[m] >= 0 && !((edge_of_odd_a_[m] == a && edge_of_odd_b_[m] == b) ||
                                      (edge_of_odd_a_[m] == b && edge_of_odd_b_[m] == a)))
        return false;
    }
    return true;
  }

  void accept(const Group& g) {
    face_used_[g.middle] = 1;
    for (int i = 0; i < 3; ++i) {
      face_used_[g.corner[i]] = 1;
      label_[g.odd[i]] = kOdd;
      label_[g.even[i]] = kEven;
      edge_of_odd_a_[g.odd[i]] = g.even[(i + 2) % 3];
      edge_of_odd_b_[g.odd[i]] = g.even[i];
    }
    groups_.push_back(g);
  }

  // Grows a cluster from a seed group; clusters smaller than min_cluster are undone.
  void grow(const Group& seed, int min_cluster) {
    const size_t first = groups_.size();
    const std::vector<signed char> labels_before = label_;
    const std::vector<int> a_before = edge_of_odd_a_, b_before = edge_of_odd_b_;
    accept(seed);
    int rejections = 0;
    for (size_t q = first; q < groups_.size(); ++q) {
      const Group g = groups_[q];
      for (int i = 0; i < 3; ++i) {
        if (boundary_[g.odd[i]]) continue;
        Group n;
        bool extraordinary = false;
        if (candidate(opposite_in_fan(g.middle, g.odd[i]), n, &extraordinary))
          accept(n);
        else
          rejections += extraordinary;
      }
    }
    const size_t size = groups_.size() - first;
    if (size < static_cast<size_t>(min_cluster) || static_cast<size_t>(rejections) > std::max<size_t>(8, size / 50)) {
      for (size_t q = first; q < groups_.size(); ++q) {
        face_used_[groups_[q].middle] = 0;
        for (int c : groups_[q].corner) face_used_[c] = 0;
      }
      groups_.resize(first);
      label_ = labels_before;
      edge_of_odd_a_ = a_before;
      edge_of_odd_b_ = b_before;
    }
  }

  // Seeds: each extraordinary vertex not yet labelled, smallest index first, as the even corner of each of
  // its faces in turn (the middle triangle across the corner's far edge). An edit makes vertices
  // extraordinary too (a cut leaves odd vertices on a new boundary, a flip changes four valences), and a seed
  // that is really odd would label a whole region shifted: a seed must be interior with only regular interior
  // neighbours, as every even vertex of an intact 1-to-4 split is. Open meshes whose extraordinary vertices
  // all lie on the boundary then get a second pass without that condition.
  void run(int min_cluster) {
    const int nv = m_.num_vertices();
    std::vector<std::vector<int>> faces_of(nv);
    for (int f = 0; f < static_cast<int>(m_.faces.size()); ++f)
      for (int v : m_.faces[f]) faces_of[v].push_back(f);
    auto clean = [&](int v) {
      if (boundary_[v]) return false;
      for (int f : faces_of[v])
        for (int u : m_.faces[f])
          if (u != v && (boundary_[u] || !regular(u))) return false;
      return true;
    };
    for (int pass = 0; pass < 2; ++pass) {
      if (pass == 1 && !groups_.empty()) break;
      for (int v = 0; v < nv; ++v) {
        if (regular(v) || label_[v] != kUnknown || (pass == 0 && !clean(v))) continue;
        for (int f : faces_of[v]) {
          if (face_used_[f]) continue;
          int k = 0;
          while (m_.faces[f][k] != v) ++k;
          const int o = opp_[3 * f + (k + 1) % 3];  // the edge opposite v
          if (o < 0) continue;
          Group g;
          if (candidate(o / 3, g)) {
            grow(g, min_cluster);
            if (label_[v] != kUnknown) break;
          }
        }
      }
    }
  }

  const std::vector<Group>& groups() const { return groups_; }
  const std::vector<std::uint8_t>& face_used() const { return face_used_; }
  const std::vector<signed char>& labels() const { return label_; }

 private:
  const Mesh& m_;
  const std::vector<int>& opp_;
  std::vector<int> face_count_;
  std::vector<std::uint8_t> boundary_;
  std::vector<signed char> label_;
  std::vector<std::uint8_t> face_used_;
  std::vector<int> edge_of_odd_a_, edge_of_odd_b_;
  std::vector<Group> groups_;
};

}  // namespace

PartialAnalysis analyze_partial(const Mesh& mesh, int min_cluster) {
  PartialAnalysis out;
  Hierarchy& h = out.hierarchy;
  h.levels.push_back({mesh.points, mesh.faces});
  h.details.emplace_back();
  h.choice_gap.push_back(INFINITY);
  Topology topo;
  const TopologyIssue issue = topo.build(mesh.faces, mesh.num_vertices(), false);
  if (issue.kind != TopologyIssue::kNone)
    throw NotSemiregularError("partial analysis needs a manifold triangle mesh: " + issue.describe());
  h.opposites = topo.take_opposites();
  Grower grower(mesh, h.opposites);
  grower.run(min_cluster);
  const auto& groups = grower.groups();
  out.groups = static_cast<int>(groups.size());
  out.covered.assign(mesh.num_vertices(), 0);
  for (const auto& g : groups)
    for (int i = 0; i < 3; ++i) out.covered[g.odd[i]] = out.covered[g.even[i]] = 1;
  for (std::uint8_t u : grower.face_used()) out.lost_faces += !u;
  if (groups.empty()) {
    h.stop_reason = "no intact 1-to-4 group";
    return out;
  }
  // The coarse level of the intact groups: even vertices in input order, one edge per odd vertex.
  Level coarse;
  DetailLevel d;
  std::vector<int> coarse_index(mesh.num_vertices(), -1);
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (grower.labels()[v] == kEven && out.covered[v]) {
      coarse_index[v] = static_cast<int>(d.even.size());
      d.even.push_back(v);
      coarse.points.push_back(mesh.points[v]);
    }
  std::vector<int> edge_of(mesh.num_vertices(), -1);
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    const auto& g = groups[gi];
    const int cf = static_cast<int>(coarse.faces.size());
    coarse.faces.push_back({coarse_index[g.even[2]], coarse_index[g.even[0]], coarse_index[g.even[1]]});
    for (int i = 0; i < 3; ++i) {
      const int m = g.odd[i];
      if (edge_of[m] < 0) {
        int a = coarse_index[g.even[(i + 2) % 3]], b = coarse_index[g.even[i]];
        if (a > b) std::swap(a, b);
        edge_of[m] = static_cast<int>(d.edges.size());
        d.edges.push_back({a, b});
        d.odd.push_back(m);
        d.edge_faces.push_back({cf, -1});
      } else {
        d.edge_faces[edge_of[m]][1] = cf;
      }
    }
  }
  d.wcv.resize(d.edges.size());
  d.residual.assign(d.edges.size(), Vec3{});
  for (size_t e = 0; e < d.edges.size(); ++e)
    d.wcv[e] = mesh.points[d.odd[e]] - midpoint(coarse.points[d.edges[e][0]], coarse.points[d.edges[e][1]]);
  h.levels.push_back(std::move(coarse));
  h.details.push_back(std::move(d));
  h.choice_gap.push_back(INFINITY);
  h.stop_reason = "partial analysis: " + std::to_string(out.groups) + " intact groups, " +
                  std::to_string(out.lost_faces) + " faces in none";
  return out;
}

}  // namespace hwm
