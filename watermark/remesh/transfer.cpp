#include "remesh/transfer.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "metrics/closest_point.h"

namespace hwm {

namespace {

// Barycentric coordinates of p's projection on the plane of (a, b, c), not clamped to the triangle: the
// affine extension of the triangle's attributes beyond its edges. A degenerate triangle gives its centroid's.
std::array<double, 3> plane_barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e0 = b - a, e1 = c - a, d = p - a;
  const double d00 = dot(e0, e0), d01 = dot(e0, e1), d11 = dot(e1, e1), d20 = dot(d, e0), d21 = dot(d, e1);
  const double den = d00 * d11 - d01 * d01;
  if (!(std::abs(den) > 1e-300)) return {1.0 / 3, 1.0 / 3, 1.0 / 3};
  const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  return {1 - v - w, v, w};
}

// The file's attribute values on its triangles: evaluated at barycentric weights (integers from the nearest
// corner, normals renormalised), the tolerance of extending a triangle's values beyond it, and closeness.
class AttributeSampler {
 public:
  AttributeSampler(const std::vector<Tri>& faces, const std::vector<VertexAttribute>& attributes)
      : faces_(faces), attributes_(attributes) {
    for (const VertexAttribute& a : attributes) width_ += a.components;
  }

  // The attribute values at barycentric weights `w` of input face `face`, all attributes one after the other.
  std::vector<double> evaluate(int face, const std::array<double, 3>& w) const {
    const Tri& t = faces_[face];
    const int nearest = static_cast<int>(std::max_element(w.begin(), w.end()) - w.begin());
    std::vector<double> value(width_, 0.0);
    size_t at = 0;
    for (const VertexAttribute& in : attributes_) {
      for (int k = 0; k < in.components; ++k) {
        double& x = value[at + k];
        if (in.integer) x = in.values[static_cast<size_t>(t[nearest]) * in.components + k];
        else
          for (int c = 0; c < 3; ++c) x += w[c] * in.values[static_cast<size_t>(t[c]) * in.components + k];
      }
      if (in.name == "NORMAL" && in.components == 3) {
        const double len = std::sqrt(value[at] * value[at] + value[at + 1] * value[at + 1] + value[at + 2] * value[at + 2]);
        if (len > 0)
          for (int k = 0; k < 3; ++k) value[at + k] /= len;
      }
      at += in.components;
    }
    return value;
  }

  // How far each value may stray when a triangle's values are extended beyond it: twice their spread on it.
  std::vector<double> tolerance(int face) const {
    const Tri& t = faces_[face];
    std::vector<double> tol(width_, 1e-9);
    size_t at = 0;
    for (const VertexAttribute& in : attributes_) {
      for (int k = 0; k < in.components; ++k)
        for (int a = 0; a < 3; ++a)
          for (int b = a + 1; b < 3; ++b)
            tol[at + k] = std::max(tol[at + k], 2 * std::abs(in.values[static_cast<size_t>(t[a]) * in.components + k] -
                                                             in.values[static_cast<size_t>(t[b]) * in.components + k]));
      at += in.components;
    }
    return tol;
  }

  bool close(const std::vector<double>& a, const std::vector<double>& b, const std::vector<double>& tol) const {
    size_t at = 0;
    for (const VertexAttribute& in : attributes_) {
      if (!in.integer)
        for (int k = 0; k < in.components; ++k)
          if (std::abs(a[at + k] - b[at + k]) > tol[at + k]) return false;
      at += in.components;
    }
    return true;
  }

 private:
  const std::vector<Tri>& faces_;
  const std::vector<VertexAttribute>& attributes_;
  size_t width_ = 0;  // the values of one vertex
};

// Where each remesh vertex lands on the file's surface: the closest face and the weights there.
struct Landing {
  std::vector<int> face;
  std::vector<std::array<double, 3>> weight;
};

Landing land_on_file(const Mesh& remeshed, const std::vector<Vec3>& file_points, const std::vector<Tri>& file_faces) {
  Mesh input;
  input.points = file_points;
  input.faces = file_faces;
  const TriangleBvh bvh(input);
  const int n = remeshed.num_vertices();
  Landing l;
  l.face.resize(n);
  l.weight.resize(n);
  for (int v = 0; v < n; ++v) {
    const ClosestHit h = bvh.closest(remeshed.points[v]);
    l.face[v] = h.face;
    const Tri& t = file_faces[h.face];
    l.weight[v] = barycentric(h.point, file_points[t[0]], file_points[t[1]], file_points[t[2]]);
  }
  return l;
}

// The per-vertex values into the output's attributes (names, widths, values in vertex order).
void fill_attributes(const std::vector<VertexAttribute>& attributes, const std::vector<std::vector<double>>& values,
                     TransferredMesh& out) {
  out.attributes.resize(attributes.size());
  for (size_t a = 0; a < attributes.size(); ++a) {
    out.attributes[a].name = attributes[a].name;
    out.attributes[a].components = attributes[a].components;
    out.attributes[a].integer = attributes[a].integer;
  }
  for (const std::vector<double>& value : values) {
    size_t at = 0;
    for (size_t a = 0; a < attributes.size(); ++a) {
      out.attributes[a].values.insert(out.attributes[a].values.end(), value.begin() + at, value.begin() + at + attributes[a].components);
      at += attributes[a].components;
    }
  }
}

}  // namespace

// Each face is evaluated on its first corner's input triangle: a corner that lands on a triangle whose values
// do not continue that triangle's (the two sides of a seam) takes the extended values instead, in a copy of
// the vertex (one per distinct set of values).
TransferredMesh transfer_attributes(const Mesh& remeshed, const std::vector<Vec3>& file_points,
                                    const std::vector<Tri>& file_faces, const std::vector<VertexAttribute>& attributes) {
  const Landing land = land_on_file(remeshed, file_points, file_faces);
  const AttributeSampler sampler(file_faces, attributes);
  const int n = remeshed.num_vertices();
  TransferredMesh out;
  std::vector<std::vector<double>> values;  // per output vertex
  const auto emit = [&](int v, std::vector<double> value) {
    out.points.push_back(remeshed.points[v]);
    out.surface_of.push_back(v);
    values.push_back(std::move(value));
    return static_cast<int>(out.points.size()) - 1;
  };
  std::vector<int> own(n, -1);              // the output vertex of v evaluated where v lands
  std::vector<std::vector<int>> copies(n);  // v's copies evaluated in a neighbouring chart
  out.faces.reserve(remeshed.faces.size());
  for (const Tri& t : remeshed.faces) {
    const int ref = land.face[t[0]];
    const std::vector<double> tol = sampler.tolerance(ref);
    const Tri& r = file_faces[ref];
    Tri o;
    for (int k = 0; k < 3; ++k) {
      const int v = t[k];
      if (own[v] < 0) own[v] = emit(v, sampler.evaluate(land.face[v], land.weight[v]));
      if (land.face[v] == ref) {
        o[k] = own[v];
        continue;
      }
      const std::vector<double> extended = sampler.evaluate(
          ref, plane_barycentric(remeshed.points[v], file_points[r[0]], file_points[r[1]], file_points[r[2]]));
      if (sampler.close(values[own[v]], extended, tol)) {
        o[k] = own[v];
        continue;
      }
      int found = -1;
      for (int c : copies[v])
        if (sampler.close(values[c], extended, tol)) found = c;
      if (found < 0) {
        found = emit(v, extended);
        copies[v].push_back(found);
        ++out.seam_copies;
      }
      o[k] = found;
    }
    out.faces.push_back(o);
  }
  fill_attributes(attributes, values, out);
  return out;
}

}  // namespace hwm
