// hwm remesh IN OUT --base-vertices N|auto --levels J [--json]: semiregular remeshing (watermark/remesh), and
// hwm stress-shapes OUT_DIR [--only NAME,...]: the remesher's stress catalogue written as OFF files.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <sstream>

#include "cli/commands.h"
#include "core/error.h"
#include "core/mesh_stats.h"
#include "io/atomic_file.h"
#include "remesh/remesher.h"
#include "remesh/stress_shapes.h"

namespace hwm::cli {

int cmd_remesh(int argc, char** argv) {
  Args args(argc, argv, 2, {"json", "triangulate", "binary", "normalize"});
  if (args.positionals().size() != 2)
    throw InvalidParameter("usage: hwm remesh IN OUT --base-vertices N --levels J [--normalize] [--json]");
  const std::string in = args.positionals()[0], out = args.positionals()[1];
  const bool as_json = args.flag("json");
  RemeshOptions o;
  o.base_vertices = args.integer("base-vertices", o.base_vertices);
  o.levels = args.integer("levels", o.levels);
  o.passes = args.integer("passes", o.passes);
  o.relax_rounds = args.integer("relax-rounds", o.relax_rounds);
  o.coverage_rounds = args.integer("coverage-rounds", o.coverage_rounds);
  o.iterations = args.integer("iterations", o.iterations);
  o.repair_rounds = args.integer("repair-rounds", o.repair_rounds);
  o.coverage = args.number("coverage", o.coverage);
  o.relaxation = args.number("relaxation", o.relaxation);
  o.min_angle_deg = args.number("min-angle", o.min_angle_deg);
  o.angle_rounds = args.integer("angle-rounds", o.angle_rounds);
  const bool normalize = args.flag("normalize");
  const WriteOptions wo = write_options(args);
  Mesh mesh = load_input(args, in);
  args.finish();
  if (same_file(out, in)) throw Error(out + ": refusing to overwrite the input file; choose another output");
  if (normalize) normalize_to_unit_sphere(mesh);
  RemeshReport r;
  Mesh result;
  try {
    result = remesh(mesh, o, &r);
  } catch (const MeshError& e) {
    throw MeshError(in + ": " + e.what());
  } catch (const ParameterError& e) {
    throw ParameterError(in + ": " + e.what());
  }
  write_mesh(result, out, wo);
  const Hierarchy h = analyze(result);
  nlohmann::json j = {{"input", in},          {"output", out},
                      {"base_vertices", r.base_vertices}, {"levels", r.levels},
                      {"analysed_levels", h.num_levels()}, {"vertices", r.vertices},
                      {"faces", r.faces},        {"hd", r.hd},
                      {"rms", r.rms},            {"hd_relative", r.hd_relative},
                      {"rms_relative", r.rms_relative}, {"min_angle_deg", r.min_angle_deg},
                      {"mean_min_angle_deg", r.mean_min_angle_deg}, {"max_aspect", r.max_aspect},
                      {"mean_aspect", r.mean_aspect}, {"flipped", r.flipped},
                      {"time_ms", r.ms}};
  if (as_json) {
    print(j.dump(2) + "\n");
    return 0;
  }
  std::ostringstream s;
  s << "remeshed " << in << " -> " << out << ": " << r.base_vertices << " base vertices, J = " << h.num_levels() << ", "
    << r.vertices << " vertices (" << r.ms << " ms)\n"
    << "  HD " << r.hd_relative * 100 << "% and RMS " << r.rms_relative * 100 << "% of the bounding-box diagonal\n"
    << "  min angle " << r.min_angle_deg << " deg (mean of minima " << r.mean_min_angle_deg << "), aspect max "
    << r.max_aspect << " mean " << r.mean_aspect << ", flipped triangles " << r.flipped << "\n";
  print(s.str());
  return 0;
}

int cmd_stress_shapes(int argc, char** argv) {
  Args args(argc, argv, 2, {"json", "list", "binary"});
  const bool list = args.flag("list"), as_json = args.flag("json");
  const std::string only = args.get_or("only", "");
  const WriteOptions wo = write_options(args);
  args.finish();
  std::vector<StressShape> chosen;
  if (only.empty()) chosen = stress_shapes();
  std::stringstream names(only);
  for (std::string name; std::getline(names, name, ',');) {
    const auto& all = stress_shapes();
    const auto it = std::find_if(all.begin(), all.end(), [&](const StressShape& c) { return c.name == name; });
    if (it == all.end()) make_stress_shape(name);  // throws, naming the known shapes
    chosen.push_back(*it);
  }
  nlohmann::json j = nlohmann::json::array();
  std::ostringstream s;
  if (list) {
    if (!args.positionals().empty()) throw InvalidParameter("usage: hwm stress-shapes --list | OUT_DIR [--only NAME,...]");
    for (const StressShape& c : chosen) {
      j.push_back({{"name", c.name}, {"kind", c.kind}, {"held_out", c.held_out}});
      s << c.name << ": " << c.kind << "\n";
    }
  } else {
    if (args.positionals().size() != 1) throw InvalidParameter("usage: hwm stress-shapes OUT_DIR [--only NAME,...] [--list]");
    const std::string dir = args.positionals()[0];
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw Error(dir + ": cannot create the folder: " + ec.message());
    for (const StressShape& c : chosen) {
      const Mesh m = make_stress_shape(c.name);
      const std::string out = dir + "/" + c.name + ".off";
      write_mesh(m, out, wo);
      j.push_back({{"name", c.name}, {"kind", c.kind}, {"held_out", c.held_out}, {"file", out},
                   {"vertices", m.num_vertices()}, {"faces", m.num_faces()}});
      s << out << ": " << m.num_vertices() << " vertices, " << c.kind << "\n";
    }
  }
  print(as_json ? j.dump(2) + "\n" : s.str());
  return 0;
}

}  // namespace hwm::cli
