// hwm remesh IN OUT --base-vertices N|auto --levels J [--json]: semiregular remeshing (watermark/remesh), and
// hwm stress-shapes OUT_DIR [--only NAME,...]: the remesher's stress catalogue written as OFF files.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <filesystem>
#include <sstream>

#include "cli/command_context.h"
#include "cli/command_table.h"
#include "cli/commands.h"
#include "core/error.h"
#include "core/mesh_stats.h"
#include "io/atomic_file.h"
#include "io/mesh_asset.h"
#include "remesh/remesher.h"
#include "remesh/stress_shapes.h"
#include "report/reports.h"

namespace hwm::cli {

namespace {

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

namespace {

// The remesher's options and targets from the command line (targets in percent of the diagonal).
RemeshOptions remesh_options(Args& args, bool& automatic) {
  RemeshOptions o;
  const std::string base = args.get_or("base-vertices", std::to_string(o.base_vertices));
  automatic = base == "auto";
  if (!automatic) o.base_vertices = args.integer("base-vertices", o.base_vertices);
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
  o.max_hd = args.number("max-hd", o.max_hd * 100) / 100;
  o.max_rms = args.number("max-rms", o.max_rms * 100) / 100;
  o.max_flipped = args.integer("max-flipped", o.max_flipped);
  return o;
}

// The remesh at the asked size (or the searched one), and for a fixed size that misses a target, the search
// of the sizes above it for one that meets them all (`proposal`). Errors name the input.
// The search is not started when one try at the next size would already take longer than the budget (a try
// costs about the remesh's own time times the growth): a CAD part whose remesh took 447 s then spent as long
// again on a proposal that the 60 s budget could not hold. `skipped` says why.
Mesh remesh_and_propose(const Mesh& mesh, const std::string& in, const RemeshOptions& o, bool automatic, bool propose,
                        const AutoBase& ab, RemeshReport& r, std::optional<RemeshReport>& proposal,
                        std::string& skipped) {
  try {
    command_progress().phase("remeshing");
    Mesh result = automatic ? remesh_auto(mesh, o, ab, &r, command_progress()) : remesh(mesh, o, &r, command_progress());
    if (!automatic && !r.targets_met() && propose && o.base_vertices < mesh.num_vertices() / 2) {
      // From the size the decimation reached, when it stopped above the one asked (a CAD part asked for 200
      // stops at 389; a search from 300 remeshed it again to the same result).
      RemeshOptions from = o;
      from.base_vertices = static_cast<int>(std::lround(std::max(o.base_vertices, r.base_vertices) * ab.growth));
      const double estimate = r.ms / 1000 * ab.growth;
      if (from.base_vertices >= mesh.num_vertices()) {
        // no larger size to try
      } else if (estimate > ab.budget_s) {
        std::ostringstream why;
        why << "a try at " << from.base_vertices << " base vertices would take about " << std::lround(estimate)
            << " s, over the --budget of " << ab.budget_s << " s, so no larger size was searched";
        skipped = why.str();
      } else {
        RemeshReport p;
        remesh_auto(mesh, from, ab, &p);
        proposal = p;
      }
    }
    return result;
  } catch (const MeshError& e) {
    throw MeshError(in + ": " + e.what());
  } catch (const ParameterError& e) {
    throw ParameterError(in + ": " + e.what());
  }
}

// The proposal's fields in `j`, and the advice the warning gives.
std::string proposal_advice(const std::optional<RemeshReport>& proposal, const std::string& skipped,
                            const RemeshOptions& o, nlohmann::json& j) {
  if (!skipped.empty()) {
    j["proposed_base_vertices"] = nullptr;
    j["proposal_skipped"] = skipped;
    return "; " + skipped + " (--budget S searches)";
  }
  if (!proposal) return "";
  const RemeshTry* met = nullptr;
  for (const RemeshTry& t : proposal->tried)
    if (t.met) met = &t;
  j["proposed_base_vertices"] = met ? nlohmann::json(met->base_vertices) : nlohmann::json(nullptr);
  j["proposal_tried"] = report::remesh_json(*proposal, o)["tried"];
  return met ? "; " + std::to_string(met->base_vertices) + " base vertices meet every target: rerun with --base-vertices " +
                   std::to_string(met->base_vertices) + " (or auto)"
             : "; no base size up to " + std::to_string(proposal->tried.back().base_vertices) +
                   " met them within the budget (--budget S searches longer)";
}

std::string remesh_text(const std::string& in, const std::string& out, bool write, bool automatic, int levels,
                        const RemeshReport& r, const std::vector<std::string>& notes) {
  std::ostringstream s;
  s << "remeshed " << in << " -> " << (write ? out : std::string("(not written)")) << ": " << r.base_vertices
    << " base vertices" << (automatic ? " (auto)" : "") << ", J = " << levels << ", " << r.vertices
    << " vertices (" << r.ms << " ms)\n"
    << "  HD " << r.hd_relative * 100 << "% and RMS " << r.rms_relative * 100 << "% of the bounding-box diagonal\n"
    << "  min angle " << r.min_angle_deg << " deg (mean of minima " << r.mean_min_angle_deg << "), aspect max "
    << r.max_aspect << " mean " << r.mean_aspect << ", flipped triangles " << r.flipped << "\n";
  for (const LevelQuality& q : r.level_quality)
    s << "  level " << q.level << ": " << q.vertices << " vertices, min angle " << q.min_angle_deg << " deg, aspect max "
      << q.max_aspect << ", flipped " << q.flipped << "\n";
  for (const RemeshTry& t : r.tried)
    s << "  tried " << t.base_vertices << " base vertices: HD " << t.hd_relative * 100 << "%, RMS " << t.rms_relative * 100
      << "%, min angle " << t.min_angle_deg << ", flipped " << t.flipped << (t.met ? " (meets the targets)" : "") << "\n";
  s << "  targets " << (r.targets_met() ? "met" : "missed: " + joined(r.missed)) << "\n";
  for (const std::string& n : notes) s << "  note: " << n << "\n";
  return s.str();
}

}  // namespace

int cmd_remesh(int argc, char** argv) {
  Args args(argc, argv, 2, {"json", "triangulate", "binary", "normalize", "allow-missed", "strict", "no-propose"});
  if (args.positionals().size() != 2) throw usage_error("remesh");
  const std::string in = args.positionals()[0], out = args.positionals()[1];
  const bool as_json = args.flag("json");
  bool automatic = false;
  const RemeshOptions o = remesh_options(args, automatic);
  AutoBase ab;
  ab.budget_s = args.number("budget", ab.budget_s);
  // A missed target writes the best state reached, after a warning (--allow-missed says so explicitly);
  // --strict writes nothing and exits 3, as the remesher did before.
  const bool asked_allow = args.flag("allow-missed"), strict = args.flag("strict"), propose = !args.flag("no-propose");
  if (asked_allow && strict) throw InvalidParameter("give either --allow-missed or --strict, not both");
  const bool normalize = args.flag("normalize");
  const WriteOptions wo = write_options(args);
  // The file is kept, so that the remesh can carry its look (UVs, colours, normals, materials; mesh_asset.h).
  MeshAsset asset;
  Mesh mesh = read_input_asset(in, read_options(args), asset);
  const Mesh surface = mesh;
  args.finish();
  check_remesh_options(o);
  if (same_file(out, in)) throw Error(out + ": refusing to overwrite the input file; choose another output");
  if (normalize) normalize_to_unit_sphere(mesh);
  RemeshReport r;
  std::optional<RemeshReport> proposal;
  std::string skipped;
  const Mesh result = remesh_and_propose(mesh, in, o, automatic, propose, ab, r, proposal, skipped);
  const bool write = r.targets_met() || !strict;
  std::vector<std::string> notes;
  if (write && !memory_output(out)) write_remesh(asset, surface, result, normalize, out, wo, &notes);
  if (write) keep_output(result);
  const Hierarchy h = analyze(result);
  nlohmann::json j = report::remesh_json(r, o);
  j["input"] = in, j["output"] = out, j["written"] = write, j["analysed_levels"] = h.num_levels();
  j["auto"] = automatic;
  j["notes"] = notes;
  const std::string advice = proposal_advice(proposal, skipped, o, j);
  if (!r.targets_met()) {
    const std::string what = automatic ? "no base size tried within the budget meets every target; the best (" +
                                             std::to_string(r.base_vertices) + " base vertices) misses "
                                       : "at " + std::to_string(r.base_vertices) + " base vertices the remesh misses ";
    const std::string written = asked_allow ? "; written to " + out + " as asked (--allow-missed)"
                                            : "; written to " + out + " anyway, the best state reached (--strict writes "
                                              "nothing and exits 3)";
    warn("remesh", std::string(write ? "warning" : "error") + ": " + in + ": " + what + joined(r.missed) + advice +
                       (write ? written : "; nothing written (--strict)"));
  }
  print(as_json ? j.dump(2) + "\n" : remesh_text(in, out, write, automatic, h.num_levels(), r, notes));
  return write ? 0 : 3;  // 3: a target missed under --strict, nothing written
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
    if (!args.positionals().empty()) throw usage_error("stress-shapes");
    for (const StressShape& c : chosen) {
      j.push_back({{"name", c.name}, {"kind", c.kind}, {"held_out", c.held_out}});
      s << c.name << ": " << c.kind << "\n";
    }
  } else {
    if (args.positionals().size() != 1) throw usage_error("stress-shapes");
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
