#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <cstdio>
#include <optional>
#include <sstream>

#include "cli/command_context.h"
#include "cli/command_table.h"
#include "cli/commands.h"
#include "schemes/parameters.h"
#include "core/error.h"
#include "core/mesh_diagnosis.h"
#include "core/mesh_stats.h"
#include "schemes/high_capacity.h"
#include "wavelet/level_stats.h"
#include "io/atomic_file.h"
#include "io/mesh_asset.h"
#include "report/reports.h"
#include "wavelet/lazy_wavelet.h"

namespace hwm::cli {

ReadOptions read_options(Args& args) {
  ReadOptions ro;
  ro.triangulate = args.flag("triangulate");
  const double limit = args.number("max-vertices", static_cast<double>(kDefaultMaxVertices));
  if (limit < 1 || limit > 2147483647.0 || limit != std::floor(limit))
    throw InvalidParameter("--max-vertices must be an integer between 1 and 2147483647");
  ro.max_vertices = static_cast<long long>(limit);
  ro.weld = !args.flag("no-weld");
  ro.weld_tolerance = args.number("weld-tolerance", 0);
  if (!(ro.weld_tolerance >= 0) || !std::isfinite(ro.weld_tolerance))
    throw InvalidParameter("--weld-tolerance must be a distance of 0 or more");
  if (!ro.weld && ro.weld_tolerance > 0) throw InvalidParameter("give either --no-weld or --weld-tolerance, not both");
  ro.primitive = args.integer("primitive", -1);
  if (args.has("primitive") && ro.primitive < 0)
    throw InvalidParameter("--primitive must be 0 or more (hwm info lists a glTF file's primitives)");
  // glTF, no --primitive: the largest triangle primitive that is semiregular (else the largest).
  ro.primitive_filter = has_semiregular_levels;
  return ro;
}

Mesh load_input(Args& args, const std::string& path) { return read_input(path, read_options(args)); }

WriteOptions write_options(Args& args) {
  WriteOptions wo;
  wo.precision = args.integer("precision", 0);
  wo.binary = args.flag("binary");
  if (wo.precision < 0 || wo.precision > 17) throw InvalidParameter("--precision must be between 1 and 17");
  return wo;
}

void save_output(const Mesh& mesh, const std::string& out, const std::string& input, const WriteOptions& wo) {
  if (same_file(out, input)) throw Error(out + ": refusing to overwrite the input file; choose another output");
  write_mesh(mesh, out, wo);
}

void print(const std::string& text) {
  if (CommandContext* c = command_context()) c->printed += text;
  else std::fwrite(text.data(), 1, text.size(), stdout);
}

namespace {

// What `hwm info` learns of a file: what the reader saw, every problem of the triangles, and, when the
// triangles form a valid mesh, the multiresolution analysis.
struct FileDescription {
  ReadReport report;
  MeshDiagnosis diagnosis;
  BoundingBox bbox;
  long long polygons = 0;        // faces with more than 3 sides in the file
  std::string invalid;           // validate_mesh's verdict on the (triangulated) faces, empty when valid
  bool usable = false;           // what embed takes as it is
  bool usable_with_triangulate = false;
  std::optional<MeshStats> stats;  // the analysis, when the triangles are valid
  std::vector<HcTradeoff> hc;      // the high-capacity mark's capacity against robustness per level
  double hc_step = 0;              // at this largest step
  std::vector<std::string> suggestions;
};

FileDescription describe_file(const std::string& path, const Mesh& mesh, const ReadReport& report,
                              const AnalysisOptions& ao, const HighCapacityOptions& hc) {
  FileDescription d;
  d.report = report;
  d.diagnosis = diagnose_mesh(mesh);
  if (!mesh.points.empty()) d.bbox = bounding_box(mesh.points);
  for (const auto& [sides, count] : report.face_sides)
    if (sides > 3) d.polygons += count;
  std::vector<int> opposites;  // validation's, for the analysis
  try {
    validate_mesh(mesh, path, &opposites);
  } catch (const MeshError& e) {
    d.invalid = e.what();
    if (d.invalid.rfind(path + ": ", 0) == 0) d.invalid = d.invalid.substr(path.size() + 2);
  }
  const bool complete = report.short_faces == 0;
  d.usable = d.invalid.empty() && complete && d.polygons == 0;
  d.usable_with_triangulate = d.invalid.empty() && complete && d.polygons > 0;
  if (d.invalid.empty()) {
    const Hierarchy h = analyze(mesh, ao, command_progress(), std::move(opposites));
    d.stats = mesh_stats(mesh, h);
    if (d.stats->semiregular) d.hc = hc_tradeoff(h, hc), d.hc_step = hc.step;
  }

  auto& s = d.suggestions;
  // The commands to run next, on this file: its name (quoted when it holds a space) and outputs beside it.
  const std::filesystem::path fp(path);
  const auto beside = [&](const std::string& suffix) {
    return (fp.parent_path() / (fp.stem().string() + suffix + fp.extension().string())).string();
  };
  const auto quote = [](const std::string& x) { return x.find(' ') == std::string::npos ? x : "'" + x + "'"; };
  const std::string quoted = quote(path), remeshed = quote(beside("_semiregular")), marked = quote(beside("_marked"));
  if (d.diagnosis.faces == 0) {
    s.push_back("no surface to mark: hwm marks triangle meshes; reconstruct a surface from the points first "
                "(for example MeshLab's screened Poisson reconstruction)");
    return d;
  }
  if (report.short_faces > 0)
    s.push_back(report.short_faces == 1 ? "1 face has fewer than 3 vertices: remove it (every command but info refuses the file)"
                : std::to_string(report.short_faces) +
                " faces have fewer than 3 vertices: remove them (every command but info refuses the file)");
  if (d.polygons > 0)
    s.push_back("--triangulate fan-triangulates the " +
                (d.polygons == 1 ? std::string("polygon") : std::to_string(d.polygons) + " polygons") +
                " (every command takes it)" +
                (d.invalid.empty() ? std::string() : ", but the triangles are still not a valid mesh"));
  if (!d.invalid.empty())
    s.push_back("repair the surface in a mesh editor first (MeshLab's Cleaning and Repairing filters: remove "
                "duplicate faces and unreferenced vertices, repair non-manifold edges and vertices), then "
                "`hwm remesh` it");
  else if (d.stats && !d.stats->semiregular)
    s.push_back("`hwm remesh " + quoted + " " + remeshed + " --base-vertices 200 --levels 4" +
                (d.polygons > 0 ? " --triangulate" : "") + "` makes a semiregular mesh that can be marked");
  else if (d.stats && d.stats->semiregular)
    s.push_back("ready to mark: `hwm embed " + quoted + " " + marked + " --key K ...`" +
                (d.polygons > 0 ? " with --triangulate" : ""));
  return d;
}

nlohmann::json bbox_json(const BoundingBox& b) {
  return {{"min", {b.min.x, b.min.y, b.min.z}}, {"max", {b.max.x, b.max.y, b.max.z}}, {"diagonal", b.diagonal()}};
}

// A glTF file's primitives: what each holds and whether it was read.
nlohmann::json primitives_json(const FileDescription& d) {
  const MeshDiagnosis& g = d.diagnosis;
  nlohmann::json list = nlohmann::json::array();
  const auto was_read = [&](size_t i) {
    return std::find(d.report.primitives_read.begin(), d.report.primitives_read.end(), static_cast<int>(i)) !=
           d.report.primitives_read.end();
  };
  for (size_t i = 0; i < d.report.primitives.size(); ++i) {
    const GltfPrimitiveInfo& p = d.report.primitives[i];
    list.push_back({{"index", i}, {"mesh", p.mesh}, {"primitive", p.primitive}, {"mesh_name", p.mesh_name},
                               {"mode", p.mode}, {"vertices", p.vertices},
                               {"positions", static_cast<int>(i) == d.report.primitive_read && d.report.primitives_read.size() == 1 ? g.vertices : p.positions},
                               {"triangles", p.triangles}, {"attributes", p.attributes}, {"material", p.material},
                               {"material_name", p.material_name}, {"draco", p.draco}, {"position_type", p.position_type},
                               {"semiregular", static_cast<int>(i) == d.report.primitive_read
                                                   ? nlohmann::json(d.stats && d.stats->semiregular)
                                                   : p.semiregular < 0 ? nlohmann::json(nullptr) : nlohmann::json(p.semiregular == 1)},
                               {"read", was_read(i)}});
  }
  return list;
}

nlohmann::json description_json(const std::string& path, const FileDescription& d) {
  const MeshDiagnosis& g = d.diagnosis;
  nlohmann::json j;
  j["file"] = path;
  j["format"] = d.report.format;
  j["vertices"] = g.vertices;
  j["faces"] = g.faces;  // triangles after fan triangulation
  j["edges"] = g.edges;
  nlohmann::json sides = nlohmann::json::object();
  for (const auto& [n, count] : d.report.face_sides) sides[std::to_string(n)] = count;
  j["face_sides"] = sides;
  j["polygons"] = d.polygons;
  j["short_faces"] = d.report.short_faces;
  j["ignored_elements"] = d.report.ignored_elements;
  if (d.report.stl_facets > 0) {
    j["stl_facets"] = d.report.stl_facets;
    j["collapsed_facets"] = d.report.collapsed_facets;
  }
  j["utf16"] = d.report.utf16;
  // Welding (mesh_io.h): the file's own vertex count and the copies merged into the surface's vertices.
  j["file_vertices"] = d.report.file_vertices;
  j["welded_copies"] = d.report.welded_copies;
  j["weld_collapsed_faces"] = d.report.weld_collapsed;
  if (!d.report.weld_refused.empty()) j["weld_refused"] = d.report.weld_refused;
  if (!d.report.primitives.empty()) {
    j["primitives"] = primitives_json(d);
    j["primitive_read"] = d.report.primitive_read;
    j["primitives_read"] = d.report.primitives_read;
  }
  j["components"] = g.components;
  j["boundary_loops"] = g.boundary_loops;
  j["boundary_edges"] = g.boundary_edges;
  j["isolated_vertices"] = g.isolated_vertices;
  j["non_finite_vertices"] = g.non_finite_vertices;
  j["degenerate_faces"] = g.degenerate_faces;
  j["duplicate_faces"] = g.duplicate_faces;
  j["non_manifold_edges"] = g.non_manifold_edges;
  j["inconsistent_edges"] = g.inconsistent_edges;
  j["non_manifold_vertices"] = g.non_manifold_vertices;
  j["examples"] = {{"isolated_vertices", g.isolated_examples},
                   {"non_manifold_vertices", g.non_manifold_vertex_examples},
                   {"degenerate_faces", g.degenerate_face_examples},
                   {"non_manifold_edges", g.non_manifold_edge_examples},
                   {"inconsistent_edges", g.inconsistent_edge_examples}};
  j["bbox"] = bbox_json(d.bbox);
  j["usable"] = d.usable;
  j["usable_with_triangulate"] = d.usable_with_triangulate;
  j["problems"] = g.problems();
  if (!d.invalid.empty()) j["invalid"] = d.invalid;
  j["suggestions"] = d.suggestions;
  j["semiregular"] = d.stats && d.stats->semiregular;
  j["levels"] = d.stats ? d.stats->levels : 0;
  if (!d.stats) {
    j["reason"] = "not a valid triangle mesh: " + d.invalid;
    return j;
  }
  const MeshStats& s = *d.stats;
  j["genus"] = s.genus;
  if (!s.semiregular) j["reason"] = s.reason;
  else j["stop_reason"] = s.reason;
  j["per_level"] = nlohmann::json::array();
  for (const LevelStats& l : s.per_level)
    j["per_level"].push_back({{"level", l.level}, {"vertices", l.vertices}, {"faces", l.faces},
                              {"edges", l.edges}, {"mean_edge_length", l.mean_edge_length}});
  j["high_capacity"] = nlohmann::json::array();
  for (const HcTradeoff& t : d.hc) {
    nlohmann::json at = nlohmann::json::object();
    for (size_t i = 0; i < t.bytes_at.size(); ++i) at[std::to_string(kTradeoffBits[i])] = t.bytes_at[i];
    j["high_capacity"].push_back(
        {{"level", t.level}, {"edges", t.edges}, {"paper_bits", t.paper_bits}, {"coded_bytes", t.coded_bytes},
         {"bytes_surviving_quantization", at},
         {"text64_survives", report::survival_json(t.text64)}});
  }
  nlohmann::json hist = nlohmann::json::object();
  for (const auto& [valence, count] : s.base_valence_histogram) hist[std::to_string(valence)] = count;
  j["base_valence_histogram"] = hist;
  return j;
}

// The primitives of a glTF file, one line each, the ones read marked *.
std::string primitives_text(const FileDescription& d) {
  const MeshDiagnosis& g = d.diagnosis;
  std::ostringstream o;
  o << "  primitives (--primitive N; the one read is marked *):\n";
  for (size_t i = 0; i < d.report.primitives.size(); ++i) {
    const GltfPrimitiveInfo& p = d.report.primitives[i];
    const bool read = std::find(d.report.primitives_read.begin(), d.report.primitives_read.end(), static_cast<int>(i)) !=
                      d.report.primitives_read.end();
    o << "   " << (read ? '*' : ' ') << " " << i << ": mesh " << p.mesh;
    if (!p.mesh_name.empty()) o << " '" << p.mesh_name << "'";
    o << " primitive " << p.primitive << ", ";
    if (p.mode != 4) o << "mode " << p.mode << " (not triangles), ";
    o << p.vertices << " vertices";
    const long long positions = read && d.report.primitives_read.size() == 1 ? g.vertices : p.positions;
    if (positions > 0) o << " at " << positions << " positions";
    o << ", " << p.triangles << " triangles, " << (p.position_type.empty() ? "" : p.position_type + " positions, ");
    o << "attributes";
    for (const std::string& a : p.attributes) o << " " << a;
    if (p.material >= 0) o << ", material " << p.material << (p.material_name.empty() ? "" : " '" + p.material_name + "'");
    if (p.draco) o << ", Draco";
    if (!read && p.semiregular >= 0) o << (p.semiregular ? ", semiregular" : ", not semiregular");
    o << "\n";
  }
  if (d.report.primitives_read.size() > 1) {
    o << "  read together (a model its exporter split by material): primitives";
    for (int i : d.report.primitives_read) o << " " << i;
    o << ", " << g.vertices << " positions\n";
  }
  return o.str();
}

// Whether the mesh is semiregular, and its levels and base valences when it is.
std::string levels_text(const MeshStats& s) {
  std::ostringstream o;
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
  return o.str();
}

// The high-capacity mark's capacity against robustness at each level H (1 < H < J).
std::string tradeoff_text(const std::vector<HcTradeoff>& t, double step) {
  if (t.empty()) return "";
  std::ostringstream o;
  o << "  high-capacity capacity against robustness (--hc-level H; the coded scheme at --hc-step "
    << step << ", docs/high_capacity.md):\n";
  o << "  level     edges  paper bits  coded bytes  bytes surviving";
  for (int b : kTradeoffBits) o << " " << b;
  o << "-bit  a 64-byte text survives\n";
  for (const HcTradeoff& r : t) {
    char line[160];
    std::snprintf(line, sizeof line, "  %5d %9d %11lld %12d  ", r.level, r.edges, r.paper_bits, r.coded_bytes);
    o << line;
    std::string at;
    for (size_t i = 0; i < r.bytes_at.size(); ++i) at += (i ? "/" : "") + std::to_string(r.bytes_at[i]);
    std::snprintf(line, sizeof line, "%-27s", at.c_str());
    o << line;
    if (r.text64.sigma > 0) {
      std::snprintf(line, sizeof line, "  noise %.3g%%, %s\n", r.text64.noise_fraction * 100,
                    r.text64.quantize_bits > 0 ? (std::to_string(r.text64.quantize_bits) + "-bit quantisation").c_str()
                                               : "no quantisation");
      o << line;
    } else {
      o << "  (does not fit)\n";
    }
  }
  return o.str();
}

std::string description_text(const std::string& path, const FileDescription& d) {
  const MeshDiagnosis& g = d.diagnosis;
  std::ostringstream o;
  o << path << " (" << d.report.format << (d.report.utf16 ? ", UTF-16 text" : "") << ")\n";
  o << "  vertices " << g.vertices << ", faces " << g.faces;
  if (d.polygons > 0) o << " (triangles after fan triangulation)";
  o << ", edges " << g.edges << "\n";
  if (d.report.face_sides.size() > 1 || d.polygons > 0) {
    o << "  faces in the file by sides:";
    for (const auto& [n, count] : d.report.face_sides) o << " " << n << ":" << count;
    o << "\n";
  }
  if (d.report.stl_facets > 0)
    o << "  STL facets " << d.report.stl_facets << ", corners merged by exact position"
      << (d.report.collapsed_facets ? ", " + std::to_string(d.report.collapsed_facets) +
                                          " facets with two corners at one point dropped" : std::string())
      << "\n";
  if (d.report.ignored_elements > 0)
    o << "  " << d.report.ignored_elements << " polyline or point elements (ignored)\n";
  if (d.report.welded_copies > 0)
    o << "  " << d.report.file_vertices << " vertices in the file: " << d.report.welded_copies
      << " copies at the position of an earlier vertex (seams, split normals, a soup) welded into one surface vertex"
      << (d.report.weld_collapsed ? ", " + std::to_string(d.report.weld_collapsed) + " faces collapsed by it dropped"
                                  : std::string())
      << " (--no-weld reads them apart)\n";
  if (!d.report.weld_refused.empty())
    o << "  vertices at one position left apart: welding them would make the surface invalid ("
      << d.report.weld_refused << ")\n";
  if (!d.report.primitives.empty()) o << primitives_text(d);
  o << "  components " << g.components << ", boundary loops " << g.boundary_loops;
  if (d.stats) o << ", genus " << d.stats->genus;
  o << "\n";
  o << "  bounding box [" << d.bbox.min.x << ", " << d.bbox.min.y << ", " << d.bbox.min.z << "] - [" << d.bbox.max.x
    << ", " << d.bbox.max.y << ", " << d.bbox.max.z << "], diagonal " << d.bbox.diagonal() << "\n";
  const std::vector<std::string> problems = g.problems();
  if (!problems.empty()) {
    o << "  problems:\n";
    for (const std::string& p : problems) o << "    - " << p << "\n";
  }
  if (d.usable) o << "  a valid triangle mesh\n";
  else if (d.usable_with_triangulate) o << "  a valid triangle mesh once triangulated (--triangulate)\n";
  else o << "  not usable as it is: " << (d.invalid.empty() ? "it holds faces with fewer than 3 vertices" : d.invalid) << "\n";
  if (d.stats) o << levels_text(*d.stats) << tradeoff_text(d.hc, d.hc_step);
  for (const std::string& s : d.suggestions) o << "  next: " << s << "\n";
  return o.str();
}

}  // namespace

// `hwm info` describes every file it can parse and exits 0; only a file it cannot parse is an error.
int cmd_info(int argc, char** argv) {
  Args args(argc, argv, 2, {"json", "triangulate"});
  if (args.positionals().size() != 1) throw usage_error("info");
  const std::string path = args.positionals()[0];
  const bool json = args.flag("json");
  AnalysisOptions ao;
  if (const auto levels = args.get("max-levels")) {  // checked as every other command checks it
    WatermarkParams checked;
    set_parameter_text(checked, *find_parameter("max_levels"), *levels, "", "--max-levels");
    ao.max_levels = checked.max_levels;
  }
  WatermarkParams hc;  // --hc-step: the trade-off at another largest step
  if (const auto step = args.get("hc-step")) set_parameter_text(hc, *find_parameter("hc_step"), *step, "", "--hc-step");
  ReadOptions ro = read_options(args);
  args.finish();
  ReadReport report;
  ro.triangulate = true;  // polygons are described, and counted, whether or not --triangulate is given
  ro.validate = false;
  ro.lenient = true;
  ro.report = &report;
  const Mesh mesh = read_input(path, ro);
  const FileDescription d = describe_file(path, mesh, report, ao, hc.hc);
  print(json ? description_json(path, d).dump(2) + "\n" : description_text(path, d));
  return 0;
}

int cmd_normalize(int argc, char** argv) {
  Args args(argc, argv, 2, {"triangulate", "binary"});
  if (args.positionals().size() != 2) throw usage_error("normalize");
  const std::string in = args.positionals()[0], out = args.positionals()[1];
  const ReadOptions ro = read_options(args);
  WriteOptions wo = write_options(args);
  args.finish();
  if (same_file(out, in)) throw Error(out + ": refusing to overwrite the input file; choose another output");
  // The file is kept: an output of the input's format changes its coordinates only (mesh_asset.h).
  MeshAsset asset;
  const Mesh input = read_input_asset(in, ro, asset);
  Mesh mesh = input;
  normalize_to_unit_sphere(mesh);
  std::vector<std::string> notes;
  if (!memory_output(out)) write_version(&asset, input, mesh, out, wo, &notes);
  keep_output(mesh);
  for (const std::string& e : asset.capture.extras)
    if (e.find("other primitives") != std::string::npos && asset.keeps(out, wo.binary))
      notes.push_back("only the primitives read were normalized; the file's " + e + " keep their coordinates");
  std::string text = "wrote " + out + " (bounding-box centre at the origin, inside the unit sphere)\n";
  for (const std::string& n : notes) text += "  note: " + n + "\n";
  print(text);
  return 0;
}

}  // namespace hwm::cli
