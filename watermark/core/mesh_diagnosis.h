// What is wrong with a triangle list, all of it at once: the description `hwm info` gives of any file it
// can parse (validate_mesh stops at the first problem; this counts every kind and keeps a few examples).
// It takes any soup: repeated, degenerate and non-manifold faces, isolated vertices, no faces at all.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace hwm {

struct MeshDiagnosis {
  static constexpr int kExamples = 5;  // ids kept per kind of problem
  int vertices = 0, faces = 0, edges = 0;
  int isolated_vertices = 0, non_finite_vertices = 0;
  int degenerate_faces = 0;    // a vertex repeated inside the face
  int duplicate_faces = 0;     // the same three vertices as an earlier face, in any order
  int boundary_edges = 0;      // edges with one face
  int non_manifold_edges = 0;  // edges with more than two faces
  int inconsistent_edges = 0;  // edges whose two faces run the same way (orientation flips across them)
  int non_manifold_vertices = 0;  // vertices whose faces form more than one fan
  int components = 0;          // connected through shared vertices, isolated vertices not counted
  int boundary_loops = 0;      // cycles of boundary edges (components of the boundary-edge graph)
  std::vector<int> isolated_examples, non_manifold_vertex_examples, degenerate_face_examples;
  std::vector<std::array<int, 2>> non_manifold_edge_examples, inconsistent_edge_examples;

  // One line per kind of problem found, with examples, e.g. "3 non-manifold edges (more than two faces),
  // e.g. (551, 578)"; empty when nothing is wrong. (The verdict stays validate_mesh's: a mesh may be usable
  // and still repeat a face with the opposite orientation, a closed two-triangle sheet.)
  std::vector<std::string> problems() const;
};

MeshDiagnosis diagnose_mesh(const Mesh& mesh);

}  // namespace hwm
