#include <nlohmann/json.hpp>

#include <cstdio>
#include <sstream>

#include "cli/commands.h"
#include "core/error.h"
#include "core/mesh_stats.h"
#include "io/atomic_file.h"
#include "wavelet/lazy_wavelet.h"

namespace hwm::cli {

Mesh load_input(Args& args, const std::string& path) {
  ReadOptions ro;
  ro.triangulate = args.flag("triangulate");
  return read_mesh(path, ro);
}

WriteOptions write_options(Args& args) {
  WriteOptions wo;
  wo.precision = args.integer("precision", 0);
  wo.binary = args.flag("binary");
  if (wo.precision < 0 || wo.precision > 17) throw ParameterError("--precision must be between 1 and 17");
  return wo;
}

void save_output(const Mesh& mesh, const std::string& out, const std::string& input, const WriteOptions& wo) {
  if (same_file(out, input)) throw Error(out + ": refusing to overwrite the input file; choose another output");
  write_mesh(mesh, out, wo);
}

void print(const std::string& text) { std::fwrite(text.data(), 1, text.size(), stdout); }

static nlohmann::json stats_json(const std::string& path, const MeshStats& s) {
  nlohmann::json j;
  j["file"] = path;
  j["vertices"] = s.vertices;
  j["faces"] = s.faces;
  j["edges"] = s.edges;
  j["boundary_loops"] = s.boundary_loops;
  j["components"] = s.components;
  j["genus"] = s.genus;
  j["bbox"] = {{"min", {s.bbox.min.x, s.bbox.min.y, s.bbox.min.z}},
               {"max", {s.bbox.max.x, s.bbox.max.y, s.bbox.max.z}},
               {"diagonal", s.bbox.diagonal()}};
  j["semiregular"] = s.semiregular;
  j["levels"] = s.levels;
  if (!s.semiregular) j["reason"] = s.reason;
  else j["stop_reason"] = s.reason;
  j["per_level"] = nlohmann::json::array();
  for (const LevelStats& l : s.per_level)
    j["per_level"].push_back({{"level", l.level}, {"vertices", l.vertices}, {"faces", l.faces},
                              {"edges", l.edges}, {"mean_edge_length", l.mean_edge_length}});
  nlohmann::json hist = nlohmann::json::object();
  for (const auto& [valence, count] : s.base_valence_histogram) hist[std::to_string(valence)] = count;
  j["base_valence_histogram"] = hist;
  return j;
}

int cmd_info(int argc, char** argv) {
  Args args(argc, argv, 2, {"json", "triangulate"});
  if (args.positionals().size() != 1) throw ParameterError("usage: hwm info FILE [--json] [--max-levels N]");
  const std::string path = args.positionals()[0];
  const bool json = args.flag("json");
  AnalysisOptions ao;
  ao.max_levels = args.integer("max-levels", -1);
  const Mesh mesh = load_input(args, path);
  args.finish();
  const Hierarchy h = analyze(mesh, ao);
  const MeshStats s = mesh_stats(mesh, h);
  if (json) {
    print(stats_json(path, s).dump(2) + "\n");
    return 0;
  }
  std::ostringstream o;
  o << path << "\n  vertices " << s.vertices << ", faces " << s.faces << ", edges " << s.edges
    << "\n  components " << s.components << ", boundary loops " << s.boundary_loops << ", genus " << s.genus
    << "\n  bounding box [" << s.bbox.min.x << ", " << s.bbox.min.y << ", " << s.bbox.min.z << "] - ["
    << s.bbox.max.x << ", " << s.bbox.max.y << ", " << s.bbox.max.z << "], diagonal " << s.bbox.diagonal() << "\n";
  if (!s.semiregular) {
    o << "  not semiregular: " << s.reason << "\n";
  } else {
    o << "  semiregular, J = " << s.levels << " levels (" << s.reason << ")\n";
    o << "  level  vertices     faces     edges  mean edge length\n";
    for (const LevelStats& l : s.per_level) {
      char line[128];
      std::snprintf(line, sizeof line, "  %5d %9d %9d %9d  %.6g\n", l.level, l.vertices, l.faces, l.edges,
                    l.mean_edge_length);
      o << line;
    }
    o << "  base mesh valences:";
    for (const auto& [valence, count] : s.base_valence_histogram) o << " " << valence << ":" << count;
    o << "\n";
  }
  print(o.str());
  return 0;
}

int cmd_normalize(int argc, char** argv) {
  Args args(argc, argv, 2, {"triangulate", "binary"});
  if (args.positionals().size() != 2) throw ParameterError("usage: hwm normalize IN OUT [--precision N]");
  const std::string in = args.positionals()[0], out = args.positionals()[1];
  ReadOptions ro;
  ro.triangulate = args.flag("triangulate");
  WriteOptions wo = write_options(args);
  args.finish();
  Mesh mesh = read_mesh(in, ro);
  normalize_to_unit_sphere(mesh);
  save_output(mesh, out, in, wo);
  print("wrote " + out + " (bounding-box centre at the origin, inside the unit sphere)\n");
  return 0;
}

}  // namespace hwm::cli
