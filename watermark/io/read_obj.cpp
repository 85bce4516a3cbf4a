// Wavefront OBJ: v (with optional colours), f with v/vt/vn references and negative indices, polygons; what the
// file holds beside the surface is noted for the asset.
#include "io/mesh_read.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <unordered_map>

#include <tbb/parallel_for.h>
#include <tbb/parallel_pipeline.h>

#include "core/error.h"
#include "io/atomic_file.h"
#include "io/file_names.h"
#include "io/number_text.h"
#include "io/gltf_io.h"

namespace hwm::io_detail {

Mesh read_obj(std::string_view data, const std::string& path, const ReadOptions& opt) {
  Lines lines(data);
  std::string_view line;
  std::vector<std::string_view> tok;
  Mesh m;
  std::vector<int> poly;
  struct PendingFace { std::vector<long long> idx; int line; };
  std::vector<long long> raw;
  bool any_vertex_line = false;
  while (lines.next(line)) {
    split(line, tok);
    if (tok.empty()) continue;
    if (tok[0] == "v") {
      any_vertex_line = true;
      if (static_cast<long long>(m.points.size()) >= opt.max_vertices)
        check_vertex_limit(static_cast<long long>(m.points.size()) + 1, opt, path);
      if (tok.size() < 4) fail(path, "line " + std::to_string(lines.number()) + ": a vertex needs 3 coordinates");
      m.points.push_back({parse_double(tok[1], path, lines.number()), parse_double(tok[2], path, lines.number()),
                          parse_double(tok[3], path, lines.number())});
      if (opt.capture) {
        const size_t from = static_cast<size_t>(tok[1].data() - data.data());
        const size_t to = static_cast<size_t>(tok[3].data() + tok[3].size() - data.data());
        opt.capture->text_spans.push_back({from, to - from, m.num_vertices() - 1, -1});
        if (tok.size() > 4) note_extra(*opt.capture, tok.size() >= 7 ? "vertex colours" : "vertex weights");
      }
    } else if (tok[0] == "f") {
      poly.clear();
      std::vector<std::array<int, 3>> corners;
      for (size_t k = 1; k < tok.size(); ++k) {
        std::string_view t = tok[k];
        const size_t slash = t.find('/');
        std::string_view rest = slash != std::string_view::npos ? t.substr(slash + 1) : std::string_view();
        if (slash != std::string_view::npos) t = t.substr(0, slash);
        long long idx = parse_int(t, path, lines.number());
        const long long nv = static_cast<long long>(m.points.size());
        if (idx < 0) idx = nv + idx + 1;  // relative index
        if (idx < 1 || idx > nv)
          fail(path, "line " + std::to_string(lines.number()) + ": vertex index " + std::string(tok[k]) +
                         " out of range (" + std::to_string(nv) + " vertices so far)");
        poly.push_back(static_cast<int>(idx - 1));
        if (opt.capture) {  // v/vt/vn: the texture coordinate's and the normal's indices, when valid
          const auto index_of = [&](std::string_view part, size_t count) {
            long long i = 0;
            if (part.empty() || parse_all(part, i) != std::errc()) return -1;
            if (i < 0) i = static_cast<long long>(count) + i + 1;
            return i >= 1 && i <= static_cast<long long>(count) ? static_cast<int>(i - 1) : -1;
          };
          const size_t s2 = rest.find('/');
          const int vt = index_of(rest.substr(0, s2), opt.capture->obj_uvs.size());
          const int vn = s2 != std::string_view::npos ? index_of(rest.substr(s2 + 1), opt.capture->obj_normals.size()) : -1;
          corners.push_back({static_cast<int>(idx - 1), vt, vn});
        }
      }
      const size_t before = m.faces.size();
      add_polygon(m, poly, opt, path, lines.number());
      if (opt.capture)  // the corners of the triangles add_polygon made: a fan from the first corner
        for (size_t i = 1; i + 1 < corners.size() && before + i - 1 < m.faces.size(); ++i)
          opt.capture->obj_corners.insert(opt.capture->obj_corners.end(), {corners[0], corners[i], corners[i + 1]});
    } else if (opt.capture && (tok[0] == "vt" || tok[0] == "vn")) {
      std::array<double, 3> v{0, 0, 0};
      for (size_t k = 1; k < tok.size() && k <= 3; ++k) v[k - 1] = parse_double(tok[k], path, lines.number());
      (tok[0] == "vt" ? opt.capture->obj_uvs : opt.capture->obj_normals).push_back(v);
    } else if (opt.capture && tok[0] == "mtllib") {
      opt.capture->obj_material_lines.emplace_back(line);
    } else if (opt.capture && tok[0] == "usemtl" &&
               std::none_of(opt.capture->obj_material_lines.begin(), opt.capture->obj_material_lines.end(),
                            [](const std::string& l) { return l.rfind("usemtl", 0) == 0; })) {
      opt.capture->obj_material_lines.emplace_back(line);
    } else if ((tok[0] == "l" || tok[0] == "p") && opt.report) {
      ++opt.report->ignored_elements;
    }
    if (opt.capture && tok[0] != "v" && tok[0] != "f" && tok[0][0] != '#') note_extra(*opt.capture, "'" + std::string(tok[0]) + "' lines");
  }
  if (opt.report) opt.report->format = "OBJ";
  if (!any_vertex_line && m.faces.empty()) fail(path, "not an OBJ mesh (no 'v' or 'f' lines)");
  return m;
}

}  // namespace hwm::io_detail
